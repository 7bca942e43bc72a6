/* nls_sens.h — internal: the simultaneous sensitivity corrector's Newton
 * iteration with its Ns + 1 linear systems solved together (nls_sens.c). */
#ifndef FPM_SIM_NLS_SENS_H
#define FPM_SIM_NLS_SENS_H

#include <sundials/sundials_nonlinearsolver.h>
#include <sundials/sundials_nvector.h>

/* SUNDIALS's Newton iteration for ns sensitivities of states like y, for
 * CVodeSetNonlinearSolverSensSim of a run whose linear solver is
 * newton.c's and whose user data is its fpm_rhs_ctx; NULL if out of
 * memory.  The caller frees it (SUNNonlinSolFree) after CVodeFree. */
SUNNonlinearSolver fpm_nls_sens_create(int ns, N_Vector y, SUNContext ctx);

#endif
