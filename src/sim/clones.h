/* clones.h — FPM_CLONES: a function also compiled for AVX2, the version
 * chosen when the program is loaded, where the processor has it
 * (target_clones; vector.c, dense.c).  The clones do the same operations
 * in the same order, so the bits do not depend on the choice.
 *
 * Not under ThreadSanitizer: the loader calls each clone's resolver before
 * the sanitizer's runtime has started, and the instrumented resolver
 * crashed the process before main (clang 14).  The default version alone
 * is then compiled. */
#ifndef FPM_SIM_CLONES_H
#define FPM_SIM_CLONES_H

#if defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define FPM_NO_CLONES 1
#endif
#endif
#if defined(__SANITIZE_THREAD__)
#define FPM_NO_CLONES 1
#endif

#ifdef FPM_NO_CLONES
#define FPM_CLONES
#else
#define FPM_CLONES __attribute__((target_clones("avx2", "default")))
#endif

#endif
