/* The rep movsb cliff: glibc's memcpy of a block at or above its `rep movsb` threshold (4 kB on
 * this host's AVX2 path) takes ~30 times as long when the destination lies 8 to 31 bytes past the
 * source modulo 4096, on this host's CPU. Our generated functions return their matrices by value
 * (rustc copies a returned local into the caller's slot: the 30-link chain's M and C are 7.2 kB),
 * so whether a call pays the cliff depends on where the two stack frames happen to lie. A dev
 * script, outside the product; see scripts/pinocchio/README.md.
 *
 *   cc -O2 scripts/pinocchio/memcpy_cliff.c -o /tmp/memcpy_cliff && /tmp/memcpy_cliff [bytes]
 *   GLIBC_TUNABLES=glibc.cpu.x86_rep_movsb_threshold=1000000000 /tmp/memcpy_cliff   # no cliff
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double now_ns(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return t.tv_sec * 1e9 + t.tv_nsec;
}

int main(int argc, char **argv) {
  size_t n = argc > 1 ? strtoul(argv[1], NULL, 10) : 7200; /* a 30 × 30 matrix of f64 */
  enum { CALLS = 20000 };
  char *buf = aligned_alloc(4096, 1 << 20);
  if (buf == NULL || n == 0 || n > (1 << 18)) {
    fprintf(stderr, "usage: %s [bytes, 1 to 262144]\n", argv[0]);
    return 2;
  }
  memset(buf, 1, 1 << 20);
  printf("memcpy of %zu bytes, mean over %d calls\n", n, CALLS);
  printf("(dst - src) mod 4096   ns per copy\n");
  for (int d = 0; d < 4096; d += d < 128 ? 8 : 1024) {
    char *src = buf + 8192 + 24, *dst = buf + 8192 + 24 + 2 * 65536 + d;
    double t = now_ns();
    for (int i = 0; i < CALLS; i++) {
      memcpy(dst, src, n);
      __asm__ volatile("" : : "r"(dst) : "memory");
    }
    printf("%21d   %9.0f\n", d, (now_ns() - t) / CALLS);
  }
  return 0;
}
