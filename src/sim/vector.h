/* vector.h — internal: CVODES's serial vectors with their hot operations
 * compiled with this project (vector.c). */
#ifndef FPM_SIM_VECTOR_H
#define FPM_SIM_VECTOR_H

#include <nvector/nvector_serial.h>

/* Replace the hot operations of serial vector v (and of every clone made
 * from it afterwards) by the same arithmetic built with the project's
 * flags; results are bit for bit those of SUNDIALS's own.  Enables the
 * fused and vector-array operations. */
void fpm_vector_fast(N_Vector v);

#endif
