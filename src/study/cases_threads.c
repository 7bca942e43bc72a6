/* cases_threads.c — the cases of a robust study evaluated on the threads of
 * one process (cases_threads.h).
 *
 * A robust evaluation is S independent case evaluations (each with its
 * own evaluator, model and simulation: fpm_study_eval_case), aggregated in
 * the order of the cases (study_eval.c).  On a process that may use more
 * than one CPU they are handed out one at a time to the calling thread and
 * its helpers, one thread a CPU (at most one a case and
 * FPM_MAX_THREADS), each taking the next case not yet taken (the
 * cases differ in cost, 0.01 to 0.2 s in the servo co-design), and the
 * aggregate waits for all.  Which thread evaluates a case does not change
 * its answer, so the result files are the one-thread run's, byte for byte.
 * The cases' simulations then make their output samples on their own
 * thread: as many threads as CPUs.  Under mpirun the ranks share the cases
 * (cases_mpi.c), and a rank with more than one CPU (mpirun's
 * --map-by slot:PE=k) evaluates its share, every R-th case, on such a pool
 * of threads (fpm_cases_threads_pool).
 */
#include "cases_threads.h"

#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>

#include "flexpm/cpus.h"

struct fpm_case_threads {
  fpm_study_eval *ev;
  int nthreads; /* with the calling one */
  pthread_t helper[FPM_MAX_THREADS - 1];
  pthread_mutex_t mu;
  pthread_cond_t go, done;
  long job; /* the evaluation being made (counts up) */
  int busy; /* helpers that have not finished that job yet */
  int stop;
  const double *x; /* the job: the design and whether gradients are wanted, */
  int want_grad;
  int first, stride; /* and its cases: first, first + stride, ... */
  atomic_int next;   /* the next of them not yet taken, counted from 0 */
  int runner;        /* 1: the evaluator's runner (attach), 0: a pool */
};

int fpm_cases_threads_wanted(const fpm_study *st, int ranks)
{
  return ranks > 1 ? 1 : fpm_cpus_threads(fpm_study_ncases(st));
}

int fpm_cases_threads_share_wanted(const fpm_study *st, int ranks)
{
  return fpm_cpus_threads((fpm_study_ncases(st) + ranks - 1) / ranks);
}

/* Take and evaluate cases of the job until none is left. */
static void take_cases(fpm_case_threads *t)
{
  const int n = fpm_study_eval_ncases(t->ev);
  for (int s; (s = t->first + atomic_fetch_add(&t->next, 1) * t->stride) < n;)
    fpm_study_eval_case(t->ev, s, t->x, t->want_grad);
}

static void *helper(void *arg)
{
  fpm_case_threads *t = arg;
  long seen = 0;
  pthread_mutex_lock(&t->mu);
  for (;;) {
    while (!t->stop && t->job == seen)
      pthread_cond_wait(&t->go, &t->mu);
    if (t->stop) break;
    seen = t->job;
    pthread_mutex_unlock(&t->mu);
    take_cases(t);
    pthread_mutex_lock(&t->mu);
    if (--t->busy == 0) pthread_cond_signal(&t->done);
  }
  pthread_mutex_unlock(&t->mu);
  return NULL;
}

void fpm_cases_threads_share(fpm_case_threads *t, const double *x, int want_grad, int first,
                             int stride)
{
  pthread_mutex_lock(&t->mu);
  t->x = x;
  t->want_grad = want_grad;
  t->first = first;
  t->stride = stride;
  atomic_store(&t->next, 0);
  t->busy = t->nthreads - 1;
  t->job++;
  pthread_cond_broadcast(&t->go);
  pthread_mutex_unlock(&t->mu);
  take_cases(t);
  pthread_mutex_lock(&t->mu);
  while (t->busy > 0)
    pthread_cond_wait(&t->done, &t->mu);
  pthread_mutex_unlock(&t->mu);
}

/* The study's runner (fpm_study_cases_fn): every case. */
static void run_cases(fpm_study_eval *ev, const double *x, int want_grad, void *ud)
{
  (void)ev;
  fpm_cases_threads_share(ud, x, want_grad, 0, 1);
}

/* Ask the helpers to end and join them. */
static void stop_helpers(fpm_case_threads *t)
{
  pthread_mutex_lock(&t->mu);
  t->stop = 1;
  pthread_cond_broadcast(&t->go);
  pthread_mutex_unlock(&t->mu);
  for (int i = 0; i < t->nthreads - 1; i++)
    pthread_join(t->helper[i], NULL);
}

static void destroy(fpm_case_threads *t)
{
  pthread_cond_destroy(&t->done);
  pthread_cond_destroy(&t->go);
  pthread_mutex_destroy(&t->mu);
  free(t);
}

/* The helpers started and the cases' samples on their own thread. */
static fpm_case_threads *start(fpm_study_eval *ev, int n, fpm_error *err)
{
  fpm_case_threads *t = calloc(1, sizeof *t);
  if (!t || n < 2) {
    free(t);
    fpm_error_set(err, n < 2 ? FPM_ERR_ARG : FPM_ERR_NOMEM, -1, 0,
                  n < 2 ? "the cases' threads: %d thread(s), at least 2 expected" : "out of memory",
                  n);
    return NULL;
  }
  t->ev = ev;
  t->nthreads = 1;
  atomic_init(&t->next, 0);
  pthread_mutex_init(&t->mu, NULL);
  pthread_cond_init(&t->go, NULL);
  pthread_cond_init(&t->done, NULL);
  if (n > FPM_MAX_THREADS) n = FPM_MAX_THREADS;
  while (t->nthreads < n && fpm_thread_start(&t->helper[t->nthreads - 1], helper, t) == 0)
    t->nthreads++;
  if (t->nthreads == 1) {
    destroy(t);
    fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "could not start a thread for the study's cases");
    return NULL;
  }
  fpm_study_eval_set_sample_thread(ev, 0);
  return t;
}

fpm_case_threads *fpm_cases_threads_attach(fpm_study_eval *ev, int n, fpm_error *err)
{
  fpm_case_threads *t = start(ev, n, err);
  if (t) {
    t->runner = 1;
    fpm_study_eval_set_runner(ev, run_cases, t);
  }
  return t;
}

fpm_case_threads *fpm_cases_threads_pool(fpm_study_eval *ev, int n, fpm_error *err)
{
  return start(ev, n, err);
}

int fpm_cases_threads_count(const fpm_case_threads *t)
{
  return t ? t->nthreads : 1;
}

void fpm_cases_threads_release(fpm_study_eval *ev, fpm_case_threads *t)
{
  if (!t) return;
  stop_helpers(t);
  if (t->runner) fpm_study_eval_set_runner(ev, NULL, NULL);
  fpm_study_eval_set_sample_thread(ev, 1);
  destroy(t);
}
