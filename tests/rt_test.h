/* rt_test.h - the few macros every C test uses. A check that fails prints where and why and the
 * test exits 1 at the end; nothing here can pass without checking something. */
#ifndef RT_TEST_H
#define RT_TEST_H
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int rt_test_failures;
static int rt_test_checks;

/* in[0..n) as base64 into out (4 * ceil(n / 3) + 1 bytes): a generated glTF's data: URI */
static inline void rt_test_base64(const unsigned char *in, size_t n, char *out)
{
    static const char tab[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    size_t o = 0;
    for (size_t i = 0; i < n; i += 3) {
        unsigned v = (unsigned)in[i] << 16 | (i + 1 < n ? (unsigned)in[i + 1] << 8 : 0u) | (i + 2 < n ? in[i + 2] : 0u);
        out[o++] = tab[v >> 18 & 63];
        out[o++] = tab[v >> 12 & 63];
        out[o++] = i + 1 < n ? tab[v >> 6 & 63] : '=';
        out[o++] = i + 2 < n ? tab[v & 63] : '=';
    }
    out[o] = '\0';
}

/* splitmix64 on *state, as a double in [0, 1): the tests' reproducible randomness */
static inline double rt_test_u01(unsigned long long *state)
{
    unsigned long long z = (*state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return (double)(z >> 11) * 0x1.0p-53;
}

#define CHECK(cond, ...)                                                                          \
    do {                                                                                          \
        ++rt_test_checks;                                                                         \
        if (!(cond)) {                                                                            \
            ++rt_test_failures;                                                                   \
            fprintf(stderr, "%s:%d: CHECK(%s) failed: ", __FILE__, __LINE__, #cond);              \
            fprintf(stderr, __VA_ARGS__);                                                         \
            fputc('\n', stderr);                                                                  \
        }                                                                                         \
    } while (0)

/* REQUIRE evaluates its condition once (it may be a call with side effects), then stops. */
#define REQUIRE(cond, ...)                                                                        \
    do {                                                                                          \
        ++rt_test_checks;                                                                         \
        if (!(cond)) {                                                                            \
            ++rt_test_failures;                                                                   \
            fprintf(stderr, "%s:%d: REQUIRE(%s) failed: ", __FILE__, __LINE__, #cond);            \
            fprintf(stderr, __VA_ARGS__);                                                         \
            fputc('\n', stderr);                                                                  \
            exit(1);                                                                              \
        }                                                                                         \
    } while (0)

/* A refused input's message (rt_last_error) is one line that starts with the file's path; it is
 * printed after the variant's name for the log. */
static inline void rt_test_bad_file_message(const char *variant, const char *path, const char *msg)
{
    CHECK(msg && strstr(msg, path) == msg && !strchr(msg, '\n'), "%s: message '%s'", path, msg ? msg : "");
    printf("%s -> %s\n", variant, msg ? msg : "");
}

/* The texels (n of `words` 32-bit words each, rows of `width`) in which two pass images differ,
 * checked to be none; the first is printed with both values, a's named na and b's nb. */
static inline size_t rt_test_image_diffs(const char *tag, const char *what, const void *a, const void *b, size_t n,
                                         size_t words, size_t width, const char *na, const char *nb)
{
    const uint32_t *x = a, *y = b;
    size_t differ = 0;
    for (size_t i = 0; i < n; ++i) {
        size_t w = 0;
        while (w < words && x[i * words + w] == y[i * words + w])
            ++w;
        if (w == words)
            continue;
        if (differ++ == 0) {
            float fx, fy;
            memcpy(&fx, &x[i * words + w], sizeof fx);
            memcpy(&fy, &y[i * words + w], sizeof fy);
            printf("  %s: %s first differs at pixel (%zu, %zu), word %zu: %s %a, %s %a\n", tag, what, i % width,
                   i / width, w, na, (double)fx, nb, (double)fy);
        }
    }
    CHECK(differ == 0, "%s: %zu of %zu %s texels differ between %s and %s", tag, differ, n, what, nb, na);
    return differ;
}

static inline int rt_test_finish(const char *name)
{
    if (rt_test_checks == 0) {
        fprintf(stderr, "%s: no checks ran\n", name);
        return 1;
    }
    printf("%s: %d checks, %d failed\n", name, rt_test_checks, rt_test_failures);
    return rt_test_failures ? 1 : 0;
}
#endif
