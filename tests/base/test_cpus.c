/* test_cpus.c — fpm_cpus_available and fpm_cpus_online (src/base/cpus.c):
 * the first follows this process's affinity mask, so a process bound to
 * one CPU (as mpirun binds a rank) is told 1, and its whole mask again
 * once unbound, and a thread's share limits what that thread is told; the
 * second is the machine's CPUs online. */
#define _GNU_SOURCE /* sched_setaffinity, CPU_* */
#include <pthread.h>
#include <sched.h>
#include <signal.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <unistd.h>

#include <cmocka.h>

#include "flexpm/cpus.h"

static void test_follows_the_affinity_mask(void **state)
{
  (void)state;
  cpu_set_t all, one;
  assert_int_equal(sched_getaffinity(0, sizeof all, &all), 0);
  const int n = CPU_COUNT(&all);
  assert_int_equal(fpm_cpus_available(), n);
  int first = 0;
  while (!CPU_ISSET(first, &all))
    first++;
  CPU_ZERO(&one);
  CPU_SET(first, &one);
  assert_int_equal(sched_setaffinity(0, sizeof one, &one), 0);
  assert_int_equal(fpm_cpus_available(), 1);
  assert_int_equal(sched_setaffinity(0, sizeof all, &all), 0);
  assert_int_equal(fpm_cpus_available(), n);
}

/* A thread's share limits what it is told, not what the others are. */
static void *shared_thread(void *arg)
{
  int *seen = arg;
  seen[0] = fpm_cpus_available();
  fpm_cpus_share(1);
  seen[1] = fpm_cpus_available();
  return NULL;
}

static void test_share(void **state)
{
  (void)state;
  const int n = fpm_cpus_available();
  int seen[2];
  pthread_t t;
  assert_int_equal(pthread_create(&t, NULL, shared_thread, seen), 0);
  pthread_join(t, NULL);
  assert_int_equal(seen[0], n);
  assert_int_equal(seen[1], 1);
  assert_int_equal(fpm_cpus_available(), n);
  fpm_cpus_share(1); /* the mask stays what it is */
  assert_int_equal(fpm_cpus_available(), 1);
  assert_int_equal(fpm_cpus_mask(), n);
  fpm_cpus_share(n + 5); /* more than the mask: the mask */
  assert_int_equal(fpm_cpus_available(), n);
  fpm_cpus_share(0);
  assert_int_equal(fpm_cpus_available(), n);
}

/* One thread a CPU, at most one a unit and FPM_MAX_THREADS, at least one;
 * the thread's share counts. */
static void test_threads(void **state)
{
  (void)state;
  const int n = fpm_cpus_available();
  assert_int_equal(fpm_cpus_threads(0), 1);
  assert_int_equal(fpm_cpus_threads(1), 1);
  assert_int_equal(fpm_cpus_threads(1000), n < FPM_MAX_THREADS ? n : FPM_MAX_THREADS);
  assert_int_equal(fpm_cpus_threads(2), n < 2 ? n : 2);
  fpm_cpus_share(1);
  assert_int_equal(fpm_cpus_threads(1000), 1);
  fpm_cpus_share(0);
}

/* A thread from fpm_thread_start blocks every signal; its starter's mask
 * is as it was. */
static void *blocked_thread(void *arg)
{
  sigset_t now;
  pthread_sigmask(SIG_BLOCK, NULL, &now);
  *(int *)arg = sigismember(&now, SIGINT) && sigismember(&now, SIGTERM);
  return NULL;
}

static void test_thread_start(void **state)
{
  (void)state;
  int blocked = 0;
  pthread_t t;
  sigset_t before, after;
  pthread_sigmask(SIG_BLOCK, NULL, &before);
  assert_int_equal(fpm_thread_start(&t, blocked_thread, &blocked), 0);
  pthread_join(t, NULL);
  pthread_sigmask(SIG_BLOCK, NULL, &after);
  assert_int_equal(blocked, 1);
  assert_int_equal(sigismember(&after, SIGINT), sigismember(&before, SIGINT));
}

static void test_online(void **state)
{
  (void)state;
  const long n = sysconf(_SC_NPROCESSORS_ONLN);
  assert_true(n >= 1);
  assert_int_equal(fpm_cpus_online(), (int)n);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
    cmocka_unit_test(test_follows_the_affinity_mask),
    cmocka_unit_test(test_share),
    cmocka_unit_test(test_threads),
    cmocka_unit_test(test_thread_start),
    cmocka_unit_test(test_online),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
