// A shader that must not compile: test_gl_backend checks that the error names
// tests/gl/syntax_error.h and its line, not a position in the expanded source.
#include "core/kernels/prelude.h"
#include "tests/gl/syntax_error.h"

layout(local_size_x = 1) in;
void main() { }
