#!/usr/bin/python3
"""kernel_lint.py [--root DIR] [--known FILE] [FILE...] - the rules of core/kernels/README.md that
can be checked from the text, on core/kernels/*.h (or on the FILEs given).

One line per violation, `FILE:LINE: RULE: text`, and exit 1 if there is any; exit 0 otherwise.
Comments and string contents are removed first. Code inside an `#if`/`#ifdef`/`#ifndef` on RT_GLSL
(either branch) is language-specific (README: prelude.h is where the languages are told apart)
and exempt from the subset rules; only which files may have such code is checked.

--known FILE: violations listed there (lines `FILE: RULE: TEXT` as printed, without the line
number; `#` comments) are reported as known and do not fail; a listed violation that no longer
occurs fails, so the list only shrinks.

What is checked (README rule numbers in brackets):
  float-division   `/` or `/=` unless both operands are provably int/uint [3]: literals, locals
                   and parameters, struct fields, #define constants and function results whose
                   declared type is int or uint; anything else counts as float
  builtin-math     a call of a GLSL or libm maths function (sqrt, inversesqrt, fma, exp, log,
                   pow, trigonometry, min, max, abs, clamp, mix, sign, floor, ...) [3]; numeric.h
                   and mathx.h have no exception: the README says they are built from + - *
  float-literal    a floating literal without the f suffix (a double literal) [4, 5]
  float-constant   a float literal whose value is not exactly a float32 (not a short dyadic
                   fraction): write it as bits, rt_as_float(0x...u) [4]
  uint-literal     a hexadecimal literal without the u suffix [4]
  double           the double type outside intersect.h and xform.h (the exact-t paths) [5]
  type             a type outside the subset (unsigned, long, char, size_t, ivec, mat, ...) [7]
  conversion       a constructor or C cast (vec3(...), float(x), (uint)x): make_vec3,
                   rt_float_to_uint and friends [7]
  swizzle          .xy, .rgb, ... (a member name that is no struct field) [7]
  pointer          `->`, or a function pointer [10, 11]
  construct        goto, static, extern, typedef, union, enum, struct, `...`, brace
                   initialisers, local arrays, file-scope variables, direct recursion [11]
  function         a definition without RT_FN (or RT_FN_FLAT, RT_FN_DISPATCH), a name without the rt_ prefix (the vector
                   helpers v3_* named by the README excepted), a prototype, a second definition
                   of a name (overloading) [12]
  precise-return   `RT_FN RT_PRECISE` (Mesa rejects precise on a return type) [2]
  reserved-name    a GLSL keyword or reserved word as a name, `__` in a name or a gl_ prefix [12]
  include          no include guard; an include that is not a header of this folder in quotes [13]
  rt-glsl          RT_GLSL tested outside prelude.h and layout.h, except to declare buffers
                   (prelude.h: "kernels themselves never test RT_GLSL except to declare
                   buffers") [13]; debug_log.h, the GL step log's hooks, is GLSL only
  buffer-vec3      a vec3 member in a struct of layout.h or render_layout.h (buffer structs) [8]
  buffer-access    a buffer's GLSL name (b_nodes, ...) used directly instead of its accessor [8]
  kg-first         a function that reads a buffer through an accessor without `RT_KG kg` as its
                   first parameter [9]
Not checkable from the text and not checked: which values feed decisions [1, 2], implicit bool ->
int and decimal literals without u in uint contexts [4, 7], the sign of negated zeros [16], denormal
handling [6], buffer struct sizes (asserted by the compiler) [8].
"""
import os
import re
import sys
from fractions import Fraction

SUBSET_TYPES = {"float", "int", "uint", "bool", "vec2", "vec3", "vec4", "uvec4", "void"}
BAD_TYPES = {"unsigned", "signed", "long", "short", "char", "size_t", "ptrdiff_t", "half",
             "int8_t", "int16_t", "int32_t", "int64_t", "uint8_t", "uint16_t", "uint32_t",
             "uint64_t", "uvec2", "uvec3", "ivec2", "ivec3", "ivec4", "bvec2", "bvec3", "bvec4",
             "dvec2", "dvec3", "dvec4", "mat2", "mat3", "mat4", "mat2x2", "mat2x3", "mat2x4",
             "mat3x2", "mat3x3", "mat3x4", "mat4x2", "mat4x3", "mat4x4", "dmat2", "dmat3", "dmat4",
             "float16_t", "float32_t", "float64_t", "_Bool", "wchar_t"}
CONSTRUCTORS = {"vec2", "vec3", "vec4", "uvec4", "float", "int", "uint", "bool", "double",
                "uvec2", "uvec3", "ivec2", "ivec3", "ivec4", "bvec2", "bvec3", "bvec4",
                "mat2", "mat3", "mat4", "dvec2", "dvec3", "dvec4"}
GLSL_MATH = {"sqrt", "inversesqrt", "fma", "exp", "exp2", "log", "log2", "pow", "sin", "cos",
             "tan", "asin", "acos", "atan", "sinh", "cosh", "tanh", "asinh", "acosh", "atanh",
             "radians", "degrees", "min", "max", "abs", "clamp", "mix", "sign", "floor", "ceil",
             "trunc", "round", "roundEven", "fract", "mod", "modf", "step", "smoothstep", "isnan",
             "isinf", "length", "distance", "dot", "cross", "normalize", "faceforward",
             "reflect", "refract", "frexp", "ldexp", "floatBitsToInt", "floatBitsToUint",
             "intBitsToFloat", "uintBitsToFloat", "dFdx", "dFdy", "fwidth", "determinant",
             "inverse", "transpose", "outerProduct", "matrixCompMult", "uaddCarry",
             "usubBorrow", "umulExtended", "imulExtended"}
LIBM = {n + s for n in ("sqrt", "cbrt", "hypot", "exp", "exp2", "expm1", "log", "log2", "log10",
                        "log1p", "pow", "sin", "cos", "tan", "asin", "acos", "atan", "atan2",
                        "sinh", "cosh", "tanh", "fabs", "fmin", "fmax", "fma", "floor", "ceil",
                        "trunc", "round", "lround", "rint", "lrint", "nearbyint", "fmod",
                        "remainder", "copysign", "ldexp", "frexp", "modf", "erf", "erfc",
                        "tgamma", "lgamma", "fdim", "scalbn", "ilogb", "logb", "nextafter")
        for s in ("", "f", "l")} | {"abs", "labs", "llabs", "memcpy", "memset", "malloc", "free",
                                   "printf", "isfinite", "signbit", "fpclassify"}
# GLSL 4.50 keywords and reserved words (spec 3.6), less those the subset itself uses
GLSL_WORDS = set("""
attribute const uniform varying buffer shared coherent volatile restrict readonly writeonly
atomic_uint layout centroid flat smooth noperspective patch sample break continue do for while
switch case default if else subroutine in out inout float double int void bool true false
invariant precise discard return mat2 mat3 mat4 dmat2 dmat3 dmat4 mat2x2 mat2x3 mat2x4 dmat2x2
dmat2x3 dmat2x4 mat3x2 mat3x3 mat3x4 dmat3x2 dmat3x3 dmat3x4 mat4x2 mat4x3 mat4x4 dmat4x2 dmat4x3
dmat4x4 vec2 vec3 vec4 ivec2 ivec3 ivec4 bvec2 bvec3 bvec4 dvec2 dvec3 dvec4 uint uvec2 uvec3
uvec4 lowp mediump highp precision sampler1D sampler2D sampler3D samplerCube image1D image2D
image3D struct common partition active asm class union enum typedef template this resource
goto inline noinline public static extern external interface long short half fixed unsigned
superp input output hvec2 hvec3 hvec4 fvec2 fvec3 fvec4 sampler3DRect filter sizeof cast
namespace using
""".split())
SUBSET_WORDS = {"const", "break", "continue", "do", "for", "while", "switch", "case", "default",
                "if", "else", "float", "int", "void", "bool", "true", "false", "return", "uint",
                "vec2", "vec3", "vec4", "uvec4", "double"}
# language words the rules name separately (construct, type) are reported once, under that rule
CONSTRUCT_WORDS = {"goto", "static", "extern", "typedef", "union", "enum", "struct", "inline"}
GLSL_ONLY_FILES = set()
RT_GLSL_FILES = {"prelude.h", "layout.h"}
# GLSL-only hooks of one invocation (the step log's globals and macros; C defines its own)
RT_GLSL_ONLY_FILES = {"debug_log.h"}
BUFFER_STRUCT_FILES = {"layout.h", "render_layout.h"}
DOUBLE_FILES = {"intersect.h", "xform.h"}
# RT_FN and its C-only variants (prelude.h: always inlined; compiled per x86-64 level)
FN_MACROS = {"RT_FN", "RT_FN_FLAT", "RT_FN_DISPATCH"}
FN_PREFIXES = ("rt_", "v3_")
# functions of prelude.h's language-specific halves (macros in GLSL, static inline in C)
LANG_FUNCTIONS = {"rt_as_uint": "uint", "rt_as_float": "float", "rt_float_to_uint": "uint",
                  "rt_uint_to_float": "float", "rt_int_to_float": "float",
                  "rt_float_to_int": "int", "rt_double": "double",
                  "rt_double_to_float": "float", "make_vec2": "vec2", "make_vec3": "vec3",
                  "make_vec4": "vec4", "make_uvec4": "uvec4"}
INT_TYPES = {"int", "uint"}

TOKEN = re.compile(r"""
    (?P<num>\.?[0-9](?:[eEpP][+-]|[0-9A-Za-z_.])*)
  | (?P<id>[A-Za-z_][A-Za-z_0-9]*)
  | (?P<str>"(?:[^"\\\n]|\\.)*"|'(?:[^'\\\n]|\\.)*')
  | (?P<op>\.\.\.|<<=|>>=|->|\+\+|--|<<|>>|<=|>=|==|!=|&&|\|\||[-+*/%&|^]=|\#\#|[^\sA-Za-z_0-9])
""", re.X)


class Tok:
    __slots__ = ("kind", "text", "line")

    def __init__(self, kind, text, line):
        self.kind, self.text, self.line = kind, text, line

    def __repr__(self):
        return self.text


def strip_comments(src):
    """comments to spaces (newlines kept), string and character contents blanked"""
    out, i, n = [], 0, len(src)
    while i < n:
        c = src[i]
        if src.startswith("//", i):
            j = src.find("\n", i)
            i = n if j < 0 else j
        elif src.startswith("/*", i):
            j = src.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", src[i:j]))
            i = j
        elif c in "\"'":
            j = i + 1
            while j < n and src[j] != c and src[j] != "\n":
                j += 2 if src[j] == "\\" else 1
            out.append(c + " " * (j - i - 1) + c)
            i = j + 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


def logical_lines(text):
    """(first line number, text) with backslash continuations joined"""
    lines, buf, start = [], None, 0
    for no, line in enumerate(text.split("\n"), 1):
        if buf is None:
            buf, start = line, no
        else:
            buf += " " + line
        if buf.endswith("\\"):
            buf = buf[:-1]
            continue
        lines.append((start, buf))
        buf = None
    if buf is not None:
        lines.append((start, buf))
    return lines


def tokenize(text, line):
    toks = []
    for m in TOKEN.finditer(text):
        toks.append(Tok(m.lastgroup, m.group(), line))
    return toks


class Source:
    """one header: its directives, its common-subset tokens, its language-specific tokens"""

    def __init__(self, path, display):
        self.path, self.display, self.name = path, display, os.path.basename(path)
        self.text = strip_comments(open(path, encoding="utf-8", errors="replace").read())
        self.directives = []  # (line, directive, rest, language_specific)
        self.code = []        # tokens of the common subset
        self.lang = []        # tokens of RT_GLSL regions
        self.defines = []     # (line, name, body tokens) of common-subset #defines
        self.tests_glsl = []  # lines of directives that test RT_GLSL
        stack = []
        for no, line in logical_lines(self.text):
            s = line.strip()
            if s.startswith("#"):
                m = re.match(r"#\s*(\w*)\s*(.*)", s)
                d, rest = m.group(1), m.group(2).strip()
                glsl = re.search(r"\bRT_GLSL\b", rest) is not None
                if glsl and d in ("if", "ifdef", "ifndef", "elif"):
                    self.tests_glsl.append(no)
                if d in ("if", "ifdef", "ifndef"):
                    stack.append(glsl)
                elif d == "elif" and stack:
                    stack[-1] = stack[-1] or glsl
                elif d == "endif" and stack:
                    stack.pop()
                lang = any(stack) or (d in ("else", "elif", "endif") and glsl)
                self.directives.append((no, d, rest, any(stack)))
                if d == "define" and not any(stack):
                    m = re.match(r"(\w+)(\([^)]*\))?\s*(.*)", rest)
                    if m:
                        self.defines.append((no, m.group(1), m.group(2), tokenize(m.group(3), no)))
                continue
            (self.lang if any(stack) else self.code).extend(tokenize(line, no))


class Lint:
    def __init__(self, sources, kdir):
        self.sources, self.kdir = sources, kdir
        self.out = []
        self.fields, self.struct_names, self.fn_ret, self.int_macros = {}, set(), dict(LANG_FUNCTIONS), set()
        self.buffer_globals, self.accessors = set(), set()
        self.fn_defs = {}
        for src in sources:
            self.collect(src)

    def report(self, src, line, rule, text):
        self.out.append((src.display, line, rule, text))

    # ---------------------------------------------------------------- tables of the whole folder
    def collect(self, src):
        toks = src.code
        for i, t in enumerate(toks):
            if t.text == "RT_STRUCT_BEGIN" and i + 2 < len(toks):
                self.struct_names.add(toks[i + 2].text)
        for name, typ, _ in self.struct_fields(src):
            if name in self.fields and self.fields[name] != typ:
                self.fields[name] = None  # two types: no proof either way
            else:
                self.fields.setdefault(name, typ)
        for fn in self.functions(src):
            self.fn_ret.setdefault(fn["name"], fn["ret"])
        for no, name, params, body in src.defines:
            if params is None and len(body) == 1 and body[0].kind == "num" and self.literal_type(body[0].text) in INT_TYPES:
                self.int_macros.add(name)
            if params and re.match(r"\(\s*kg\b", params):
                self.accessors.add(name)
        for no, d, rest, lang in src.directives:
            if d == "define":
                m = re.match(r"(\w+)\s*\(\s*kg\b", rest)
                if m:
                    self.accessors.add(m.group(1))
        lt = src.lang
        for i, t in enumerate(lt):
            # layout(...) buffer Name { Type b_x[]; ... }; -> b_x
            if t.text == "buffer" and i + 2 < len(lt) and lt[i + 2].text == "{":
                j = i + 3
                while j < len(lt) and lt[j].text != "}":
                    if lt[j].kind == "id" and j + 1 < len(lt) and lt[j + 1].text in ("[", ";") and lt[j - 1].kind == "id":
                        self.buffer_globals.add(lt[j].text)
                    j += 1

    def struct_fields(self, src):
        """(name, type, line) of the members of every RT_STRUCT_BEGIN ... RT_STRUCT_END"""
        toks, res, i = src.code, [], 0
        while i < len(toks):
            if toks[i].text == "RT_STRUCT_BEGIN":
                j = i + 4
                while j < len(toks) and toks[j].text != "RT_STRUCT_END":
                    k = j
                    while k < len(toks) and toks[k].text not in (";", "RT_STRUCT_END"):
                        k += 1
                    decl = toks[j:k]
                    if decl and decl[0].kind == "id":
                        typ = decl[0].text
                        for q in range(1, len(decl)):
                            if decl[q].kind == "id" and (q == 1 or decl[q - 1].text == ","):
                                res.append((decl[q].text, typ, decl[q].line))
                    j = k + 1
                i = j
            i += 1
        return res

    def functions(self, src):
        """every top-level function definition or prototype of the common subset: dicts with
        name, ret, rt_fn, head (token index of the first specifier), params (token range),
        body (token range or None)"""
        toks, res, depth, i, stmt_start = src.code, [], 0, 0, 0
        in_struct = False
        while i < len(toks):
            t = toks[i]
            if t.text == "RT_STRUCT_BEGIN":
                in_struct = True
            elif t.text == "RT_STRUCT_END":
                in_struct = False
                i = self.skip_parens(toks, i + 1)
                stmt_start = i
                continue
            if depth == 0 and not in_struct and t.kind == "id" and i + 1 < len(toks) and toks[i + 1].text == "(" \
                    and i > stmt_start:
                close = self.skip_parens(toks, i + 1)
                nxt = toks[close].text if close < len(toks) else ""
                head = toks[stmt_start:i]
                if nxt in ("{", ";") and head and all(h.kind == "id" or h.text == "*" for h in head) \
                        and not (nxt == ";" and not FN_MACROS & {h.text for h in head}):
                    body = None
                    if nxt == "{":
                        end = self.skip_braces(toks, close)
                        body = (close, end)
                    ret = [h.text for h in head if h.text not in FN_MACROS | {"RT_PRECISE", "const"}]
                    res.append({"name": t.text, "ret": ret[-1] if ret else None, "line": t.line,
                                "rt_fn": bool(FN_MACROS & {h.text for h in head}), "head": stmt_start,
                                "params": (i + 1, close), "body": body,
                                "precise": "RT_PRECISE" in [h.text for h in head]})
                    i = body[1] if body else close + 1
                    stmt_start = i
                    continue
            if t.text == "{":
                depth += 1
            elif t.text == "}":
                depth -= 1
                if depth == 0:
                    stmt_start = i + 1
            elif t.text == ";" and depth == 0:
                stmt_start = i + 1
            elif depth == 0 and t.kind == "id" and t.text in ("RT_STRUCT_BEGIN", "RT_STATIC_ASSERT", "RT_CONST_FLOAT_ARRAY") :
                i = self.skip_parens(toks, i + 1)
                stmt_start = i
                continue
            i += 1
        return res

    @staticmethod
    def skip_parens(toks, i):
        """index after the group opening at i ('(' or '['); i itself if none opens there"""
        if i >= len(toks) or toks[i].text not in ("(", "["):
            return i
        return Lint.skip_group(toks, i, ("(", "["), (")", "]"))

    @staticmethod
    def skip_braces(toks, i):
        return Lint.skip_group(toks, i, ("{",), ("}",))

    @staticmethod
    def skip_group(toks, i, opens, closes):
        """index after the group whose first opener is at or after i (the end if it never closes)"""
        depth = 0
        while i < len(toks):
            if toks[i].text in opens:
                depth += 1
            elif toks[i].text in closes:
                depth -= 1
                if depth == 0:
                    return i + 1
            i += 1
        return i

    # ---------------------------------------------------------------------------- literals
    @staticmethod
    def literal_type(text):
        t = text.lower()
        if t.startswith("0x"):
            if "p" in t:
                return "float" if t.endswith("f") else "double"
            return "uint" if t.endswith("u") else "int"
        if "." in t or "e" in t:
            return "float" if t.endswith("f") else "double"
        return "uint" if t.endswith("u") else "int"

    def check_literal(self, src, t):
        kind = self.literal_type(t.text)
        if kind == "double":
            self.report(src, t.line, "float-literal", "%s has no f suffix (a double literal)" % t.text)
        elif kind == "float" and not t.text.lower().startswith("0x"):
            try:
                v = Fraction(t.text[:-1])
            except ValueError:
                self.report(src, t.line, "float-literal", "%s is not a literal" % t.text)
                return
            if v != 0:
                num, den = abs(v.numerator), v.denominator
                while num % 2 == 0:
                    num //= 2
                pow2 = den & (den - 1) == 0
                # exactly a float32: an odd significand below 2^24 and a binary exponent in range
                e = abs(v).numerator.bit_length() - den.bit_length()
                if not pow2 or num >= 1 << 24 or not (-149 <= e <= 127):
                    self.report(src, t.line, "float-constant",
                                "%s is not exactly a float32: write its bits, rt_as_float(0x%08Xu)"
                                % (t.text, f32_bits(float(v))))
        elif kind == "int" and t.text.lower().startswith("0x"):
            self.report(src, t.line, "uint-literal", "%s has no u suffix" % t.text)

    # ------------------------------------------------------------------------ operand typing
    def var_types(self, toks, lo, hi):
        """name -> [(index, type)] of declarations in toks[lo:hi] (parameters and locals)"""
        decl = {}
        types = SUBSET_TYPES | self.struct_names | {"double"}
        for i in range(lo, hi - 1):
            t, n = toks[i], toks[i + 1]
            if t.text in types and n.kind == "id" and i + 2 < hi and toks[i + 2].text in ("=", ";", ",", ")", "["):
                decl.setdefault(n.text, []).append((i, t.text))
                # float a, b: the names after commas of the same declaration
                j = i + 2
                while j < hi and toks[j].text not in (";", ")", "{"):
                    if toks[j].text == "," and j + 1 < hi and toks[j + 1].kind == "id" \
                            and j + 2 < hi and toks[j + 2].text in ("=", ";", ",", "["):
                        decl.setdefault(toks[j + 1].text, []).append((j, t.text))
                    if toks[j].text in ("(", "["):
                        j = self.skip_parens(toks, j)
                        continue
                    j += 1
            if t.text == "RT_INOUT" and i + 4 < hi and toks[i + 4].kind == "id":
                decl.setdefault(toks[i + 4].text, []).append((i, toks[i + 2].text))
        return decl

    def name_type(self, name, at, decl):
        best = None
        for idx, typ in decl.get(name, []):
            if idx < at:
                best = typ
        if best is None and name in self.int_macros:
            return "uint"
        return best

    def primary_type(self, toks, lo, hi, decl):
        """the type of toks[lo:hi], a postfix expression or a parenthesised one: an int type only
        when every operand in it is one (None: unknown)"""
        if lo >= hi:
            return None
        types = set()
        i = lo
        while i < hi:
            t = toks[i]
            if t.kind == "num":
                types.add(self.literal_type(t.text))
                i += 1
            elif t.kind == "id":
                # a chain: name, name(...), name[...], .field
                j, typ = i, None
                while j < hi:
                    if toks[j].kind != "id":
                        break
                    name = toks[j].text
                    if j + 1 < hi and toks[j + 1].text == "(":
                        typ = self.fn_ret.get(name)
                        j = self.skip_parens(toks, j + 1)
                    elif j == i:
                        typ = self.name_type(name, j, decl)
                        j += 1
                    else:
                        typ = self.fields.get(name)
                        j += 1
                    while j < hi and toks[j].text == "[":
                        j = self.skip_parens(toks, j)
                    if j < hi and toks[j].text == ".":
                        j += 1
                        continue
                    break
                types.add(typ)
                i = j
            else:
                i += 1
        if types and types <= INT_TYPES:
            return "int"
        return None

    def operand_left(self, toks, at, lo):
        """token range of the postfix operand that ends just before index at"""
        j = at
        while j > lo:
            t = toks[j - 1]
            if t.text in (")", "]"):
                depth, k = 0, j - 1
                while k >= lo:
                    if toks[k].text in (")", "]"):
                        depth += 1
                    elif toks[k].text in ("(", "["):
                        depth -= 1
                        if depth == 0:
                            break
                    k -= 1
                j = k
                if j > lo and toks[j - 1].kind == "id":
                    j -= 1
            elif t.kind in ("id", "num"):
                j -= 1
            else:
                break
            if j > lo and toks[j - 1].text == ".":
                j -= 1
                continue
            break
        return j, at

    def operand_right(self, toks, at, hi):
        j = at
        while j < hi and toks[j].text in ("-", "+", "~", "!"):
            j += 1
        start = j
        while j < hi:
            t = toks[j]
            if t.text == "(":
                j = self.skip_parens(toks, j)
            elif t.kind in ("id", "num"):
                j += 1
                if j < hi and toks[j].text == "(":
                    j = self.skip_parens(toks, j)
            else:
                break
            while j < hi and toks[j].text == "[":
                j = self.skip_parens(toks, j)
            if j < hi and toks[j].text == ".":
                j += 1
                continue
            break
        return start, j

    # ---------------------------------------------------------------------------- the rules
    def check(self, src):
        self.check_includes(src)
        for no, name, params, body in src.defines:
            for t in body:
                if t.kind == "num":
                    self.check_literal(src, t)
        if src.tests_glsl and src.name not in RT_GLSL_FILES and src.name not in RT_GLSL_ONLY_FILES:
            declares_buffers = any(t.text == "buffer" for t in src.lang)
            if not declares_buffers:
                self.report(src, src.tests_glsl[0], "rt-glsl",
                            "tests RT_GLSL (only prelude.h and layout.h do, or a header declaring buffers)")
        toks = src.code
        fns = self.functions(src)
        ranges = []
        for fn in fns:
            self.check_function(src, fn)
            lo = fn["head"]
            hi = fn["body"][1] if fn["body"] else fn["params"][1]
            ranges.append((lo, hi, fn))
        self.check_tokens(src, toks, ranges)
        if src.name in BUFFER_STRUCT_FILES:
            for name, typ, line in self.struct_fields(src):
                if typ == "vec3":
                    self.report(src, line, "buffer-vec3", "vec3 %s in a buffer struct (std430 pads it to 16 bytes): float[3]" % name)
        self.check_file_scope(src, toks, ranges)

    def check_includes(self, src):
        dirs = [d for d in src.directives]
        if len(dirs) < 2 or dirs[0][1] != "ifndef" or dirs[1][1] != "define" \
                or dirs[0][2].split()[:1] != dirs[1][2].split()[:1] or dirs[-1][1] != "endif":
            self.report(src, dirs[0][0] if dirs else 1, "include", "no include guard (#ifndef G / #define G ... #endif)")
        for no, d, rest, lang in dirs:
            if d != "include":
                continue
            m = re.match(r'"([^"]*)"', rest)
            if lang and rest.startswith("<"):
                continue
            if not m:
                self.report(src, no, "include", "#include %s: kernel headers are included in quotes" % rest)
                continue
            # quotes were blanked; the name comes from the raw line
            raw = open(src.path, encoding="utf-8", errors="replace").read().split("\n")[no - 1]
            m = re.search(r'#\s*include\s*"([^"]*)"', raw)
            name = m.group(1) if m else ""
            if "/" in name or not os.path.isfile(os.path.join(self.kdir, name)):
                self.report(src, no, "include", '#include "%s" is not a header of this folder' % name)

    def check_function(self, src, fn):
        name, toks = fn["name"], src.code
        if not fn["rt_fn"]:
            self.report(src, fn["line"], "function", "%s is defined without RT_FN" % name)
        if fn["precise"] and toks[fn["head"]].text in FN_MACROS:
            self.report(src, fn["line"], "precise-return", "RT_FN RT_PRECISE %s: precise on a return type" % name)
        if not name.startswith(FN_PREFIXES):
            self.report(src, fn["line"], "function", "%s has no rt_ prefix" % name)
        if fn["body"] is None:
            self.report(src, fn["line"], "function", "prototype of %s (define functions before use)" % name)
            return
        key = name
        if key in self.fn_defs:
            other = self.fn_defs[key]
            self.report(src, fn["line"], "function", "%s is also defined at %s:%d (no overloading)" % (name, other[0], other[1]))
        else:
            self.fn_defs[key] = (src.display, fn["line"])
        plo, phi = fn["params"]
        params = toks[plo + 1:phi - 1]
        blo, bhi = fn["body"]
        body = toks[blo:bhi]
        for k, t in enumerate(body):
            if t.text == name and k + 1 < len(body) and body[k + 1].text == "(":
                self.report(src, t.line, "construct", "%s calls itself (no recursion)" % name)
            if t.text in self.accessors and k + 1 < len(body) and body[k + 1].text == "(":
                if len(params) < 2 or params[0].text != "RT_KG" or params[1].text != "kg":
                    self.report(src, fn["line"], "kg-first", "%s reads a buffer (%s) but its first parameter is not RT_KG kg" % (name, t.text))
                    break
        for k in range(len(params) - 2):
            if params[k].text == "(" and params[k + 1].text == "*":
                self.report(src, params[k].line, "pointer", "function pointer parameter in %s" % name)

    def check_file_scope(self, src, toks, ranges):
        """file-scope variables: TYPE NAME followed by = ; [ outside functions and structs"""
        inside = set()
        for lo, hi, _ in ranges:
            inside.update(range(lo, hi))
        in_struct = False
        types = SUBSET_TYPES | self.struct_names
        for i, t in enumerate(toks):
            if t.text == "RT_STRUCT_BEGIN":
                in_struct = True
            elif t.text == "RT_STRUCT_END":
                in_struct = False
            if i in inside or in_struct:
                continue
            if t.text in types and i + 2 < len(toks) and toks[i + 1].kind == "id" and toks[i + 2].text in ("=", ";", "["):
                self.report(src, t.line, "construct", "file-scope variable %s (GLSL has only the buffers)" % toks[i + 1].text)

    def check_tokens(self, src, toks, ranges):
        fn_at = {}
        for lo, hi, fn in ranges:
            for k in range(lo, hi):
                fn_at[k] = (lo, hi, fn)
        decl_cache = {}
        named = set()
        depth = 0
        for i, t in enumerate(toks):
            prev = toks[i - 1] if i else None
            nxt = toks[i + 1] if i + 1 < len(toks) else None
            if t.text == "{":
                depth += 1
            elif t.text == "}":
                depth -= 1
            if t.kind == "num":
                self.check_literal(src, t)
                continue
            if t.kind == "id":
                name = t.text
                member = prev is not None and prev.text == "."
                call = nxt is not None and nxt.text == "("
                if member:
                    if re.fullmatch(r"[xyzw]{2,4}|[rgba]{2,4}|[stpq]{2,4}", name) and name not in self.fields:
                        self.report(src, t.line, "swizzle", ".%s (read components by name or v3_get)" % name)
                    continue
                if call and (name in GLSL_MATH or name in LIBM) and name not in self.fn_ret:
                    self.report(src, t.line, "builtin-math", "%s() (use numeric.h / prelude.h: rt_div, rt_sqrt, rt_minf, ...)" % name)
                elif call and name in CONSTRUCTORS and not (prev is not None and prev.text in SUBSET_TYPES | FN_MACROS) \
                        and not (i + 2 < len(toks) and toks[i + 2].text == "*"):
                    self.report(src, t.line, "conversion", "%s(...) constructor (make_vec3, rt_float_to_uint, ...)" % name)
                elif name in BAD_TYPES:
                    self.report(src, t.line, "type", "%s is not a type of the subset" % name)
                elif name == "double" and src.name not in DOUBLE_FILES:
                    self.report(src, t.line, "double", "double outside the exact-t paths (intersect.h, xform.h)")
                elif name in CONSTRUCT_WORDS:
                    self.report(src, t.line, "construct", "%s is not in the subset" % name)
                elif name in GLSL_WORDS and name not in SUBSET_WORDS:
                    if name not in named:  # the first use of each name is enough
                        self.report(src, t.line, "reserved-name", "%s is a GLSL keyword or reserved word" % name)
                    named.add(name)
                elif "__" in name or name.startswith("gl_"):
                    if name not in named:
                        self.report(src, t.line, "reserved-name", "%s (GLSL reserves __ and gl_)" % name)
                    named.add(name)
                elif name in self.buffer_globals:
                    self.report(src, t.line, "buffer-access", "%s read directly (use its RT_... accessor)" % name)
                if name in SUBSET_TYPES | self.struct_names and name != "void" and depth > 0 and nxt is not None \
                        and nxt.kind == "id" and i + 2 < len(toks) and toks[i + 2].text == "[":
                    self.report(src, t.line, "construct", "local array %s[] (no local arrays)" % nxt.text)
                continue
            if t.text == "->":
                self.report(src, t.line, "pointer", "-> (no pointers: RT_DEREF(x).field)")
            elif t.text == "...":
                self.report(src, t.line, "construct", "variadic function")
            elif t.text == "=" and nxt is not None and nxt.text == "{":
                self.report(src, t.line, "construct", "brace initialiser (declare, then assign every field)")
            elif t.text == "(" and nxt is not None and nxt.text in SUBSET_TYPES | BAD_TYPES | {"double"} \
                    and i + 3 < len(toks) and toks[i + 2].text in (")", "*") \
                    and (toks[i + 3].kind in ("id", "num") or toks[i + 3].text == "(") \
                    and not (prev is not None and (prev.kind == "id" or prev.text == ")")):
                self.report(src, t.line, "conversion", "C cast (%s) (rt_float_to_uint and friends)" % nxt.text)
            elif t.text in ("/", "/="):
                lo, hi, fn = fn_at.get(i, (0, len(toks), None))
                if (lo, hi) not in decl_cache:
                    decl_cache[(lo, hi)] = self.var_types(toks, lo, hi)
                decl = decl_cache[(lo, hi)]
                if t.text == "/=":
                    a = self.operand_left(toks, i, lo)
                else:
                    a = self.operand_left(toks, i, lo)
                b = self.operand_right(toks, i + 1, hi)
                ta = self.primary_type(toks, a[0], a[1], decl)
                tb = self.primary_type(toks, b[0], b[1], decl)
                if ta != "int" or tb != "int":
                    text = " ".join(x.text for x in toks[a[0]:b[1]]).replace(" . ", ".")
                    self.report(src, t.line, "float-division",
                                "%s (use rt_div / rt_rcp; integer / needs int or uint operands the lint can see)" % text)


def f32_bits(x):
    import struct
    try:
        return struct.unpack("<I", struct.pack("<f", x))[0]
    except OverflowError:
        return 0x7F800000


def main(argv):
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    known_path, files = None, []
    args = list(argv)
    while args:
        a = args.pop(0)
        if a == "--root" and args:
            root = args.pop(0)
        elif a == "--known" and args:
            known_path = args.pop(0)
        elif a in ("-h", "--help"):
            print(__doc__)
            return 0
        elif a.startswith("-"):
            print("kernel_lint.py: %s: unknown option" % a, file=sys.stderr)
            return 2
        else:
            files.append(a)
    kdir = os.path.join(root, "core", "kernels")
    folder = sorted(os.path.join(kdir, f) for f in os.listdir(kdir) if f.endswith(".h"))
    targets = [os.path.abspath(f) for f in files] if files else folder
    # the tables (struct fields, return types, accessors) come from the whole folder
    def display(p):
        r = os.path.relpath(p, root)
        return r if not r.startswith("..") else p
    sources = {p: Source(p, display(p)) for p in sorted(set(folder) | set(targets))}
    lint = Lint([sources[p] for p in folder] + [sources[p] for p in targets if p not in folder], kdir)
    for p in targets:
        lint.check(sources[p])
    found = sorted(set(lint.out), key=lambda v: (v[0], v[1], v[2], v[3]))
    # known violations: FILE: RULE: TEXT, matched without the line (edits above them move it)
    known = {}
    if known_path:
        for line in open(known_path, encoding="utf-8"):
            line = line.rstrip("\n")
            if not line.strip() or line.lstrip().startswith("#"):
                continue
            key = tuple(x.strip() for x in line.split(":", 2))
            known[key] = known.get(key, 0) + 1
    bad = 0
    # every GL entry point ends main() with the loop guard (core/kernels/loop_guard.h): without it
    # a driver that cuts loops short would lose work unseen
    if not files:
        for sdir in ("shaders", os.path.join("tests")):
            d = os.path.join(root, sdir)
            for name in sorted(os.listdir(d)) if os.path.isdir(d) else []:
                if not name.endswith(".comp"):
                    continue
                path = os.path.join(d, name)
                text = open(path, encoding="utf-8").read()
                if "void main()" not in text:
                    continue
                body = text[text.index("void main()"):]
                end = body.rstrip().rfind("}")
                last = [l.strip() for l in body[:end].rstrip().split("\n") if l.strip()]
                if not last or last[-1] != "rt_loop_guard();":
                    print("%s: loop guard: main() does not end with rt_loop_guard(); (core/kernels/loop_guard.h)"
                          % os.path.relpath(path, root))
                    bad += 1
    for f, no, rule, text in found:
        key = (f, rule, text)
        if known.get(key, 0) > 0:
            known[key] -= 1
            print("%s:%d: %s (known): %s" % (f, no, rule, text))
        else:
            print("%s:%d: %s: %s" % (f, no, rule, text))
            bad += 1
    for (f, rule, text), n in sorted(known.items()):
        for _ in range(n):
            print("%s: %s: %s: listed in %s but no longer found: remove it from the list"
                  % (f, rule, text, known_path))
            bad += 1
    if bad:
        print("kernel_lint: %d violation(s) of core/kernels/README.md's rules" % bad, file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
