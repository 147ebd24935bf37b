/* The host's effective clock, independent of quadloop: a chain of dependent integer adds,
 * one per cycle on any x86-64 or AArch64 core, so the rate printed [G adds/s] is the clock
 * [GHz] this CPU gave the process over the run (turbo, a busy SMT sibling on the host and a
 * hypervisor's time slicing all show in it). Built and run by bench/suite.py. */
#include <stdint.h>
#include <stdio.h>
#include <time.h>

int main(void) {
    const uint64_t n = 400000000ULL;
    uint64_t x = 1;
    struct timespec a, b;
    clock_gettime(CLOCK_MONOTONIC, &a);
    for (uint64_t i = 0; i < n; i++) {
#if defined(__x86_64__)
        __asm__ volatile("add $1, %0" : "+r"(x));
#elif defined(__aarch64__)
        __asm__ volatile("add %0, %0, #1" : "+r"(x));
#else
#error "x86-64 or AArch64 only"
#endif
    }
    clock_gettime(CLOCK_MONOTONIC, &b);
    double s = (double)(b.tv_sec - a.tv_sec) + (double)(b.tv_nsec - a.tv_nsec) * 1e-9;
    (void)x;
    printf("%.3f\n", (double)n / s / 1e9);
    return 0;
}
