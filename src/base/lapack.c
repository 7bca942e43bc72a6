/* lapack.c — LAPACKE loaded on first use (flexpm/lapack.h). */
#include "flexpm/lapack.h"

#include <dlfcn.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifndef FPM_LAPACKE_SONAME
#define FPM_LAPACKE_SONAME "liblapacke.so.3"
#endif

static fpm_lapack_api api;
static pthread_once_t once = PTHREAD_ONCE_INIT;

/* The loader's reason, then exit 127 (what a missing library at start-up
 * gives). */
static void fail(const char *what)
{
  fprintf(stderr,
          "flexpm: cannot load LAPACK: %s\n"
          "  (flexpm loads " FPM_LAPACKE_SONAME
          " when a command first needs it; on Debian it is in the package liblapacke)\n",
          what);
  exit(127);
}

static void *symbol(void *h, const char *name)
{
  void *f = dlsym(h, name);
  if (!f) fail(dlerror());
  return f;
}

static void load(void)
{
  void *h = dlopen(FPM_LAPACKE_SONAME, RTLD_NOW | RTLD_LOCAL);
  if (!h) fail(dlerror());
/* ISO C has no cast between object and function pointers; POSIX guarantees
 * that dlsym's may be converted, through this copy. */
#define RESOLVE(f)                                                                                 \
  do {                                                                                             \
    void *p = symbol(h, "LAPACKE_" #f);                                                            \
    memcpy(&api.f, &p, sizeof p);                                                                  \
  } while (0)
  RESOLVE(dgesv);
  RESOLVE(zgesv);
  RESOLVE(dgeev);
  RESOLVE(dgesvd);
  RESOLVE(dsygv);
  RESOLVE(dgelsd);
#undef RESOLVE
}

const fpm_lapack_api *fpm_lapack(void)
{
  pthread_once(&once, load);
  return &api;
}

const char *fpm_lapack_library(void)
{
  return FPM_LAPACKE_SONAME;
}
