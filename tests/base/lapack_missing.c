/* lapack_missing.c — for test_lapack: the loader of src/base/lapack.c,
 * built to look for a LAPACKE that does not exist, called once. */
#include <stdio.h>

#include "flexpm/lapack.h"

int main(void)
{
  const fpm_lapack_api *L = fpm_lapack();
  printf("solved %p\n", (void *)L); /* never reached */
  return 0;
}
