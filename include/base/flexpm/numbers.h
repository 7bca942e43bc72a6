/* flexpm/numbers.h — numbers as text, exactly: the one printer of doubles
 * that every config, JSON and CSV writer of flexpm uses, so that a value
 * written by one stage reads back bit for bit in the next. */
#ifndef FLEXPM_NUMBERS_H
#define FLEXPM_NUMBERS_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Room for any finite double in the form of fpm_num_text. */
#define FPM_NUM_LEN 32

/* The fewest significant digits (15, 16 or 17) of %.Ng that strtod reads
 * back as x. */
int fpm_num_digits(double x);

/* x in fpm_num_digits(x) digits ("%.*g") into buf; returns buf.  Non-finite
 * values print as %g does ("nan", "inf"); writers that need another form
 * (JSON null) test isfinite first. */
char *fpm_num_text(double x, char *buf, size_t size);

/* x as snprintf's "%.15g" prints it, byte for byte, in a fifth of the time
 * (the columns of the CSV writers); buf holds FPM_NUM_LEN. */
char *fpm_num_g15(double x, char *buf);

#ifdef __cplusplus
}
#endif
#endif
