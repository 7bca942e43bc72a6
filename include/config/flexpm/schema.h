/* flexpm/schema.h — the one table of config keys: section, name, type, the
 * fpm_params field it fills, bounds, unit conversion, default and help.
 *
 * Every key is described once, here; loading (study/config.c), error
 * messages, fpm_config_write_yaml and any later stage that needs to name a
 * parameter (--set, sweeps, reports) read this table.
 */
#ifndef FLEXPM_SCHEMA_H
#define FLEXPM_SCHEMA_H

#include <stddef.h>
#include <stdio.h>

#include "flexpm/params.h"
#include "flexpm/status.h"
#include "flexpm/yaml_tree.h"

typedef enum {
  FPM_KT_NUMBER,      /* double */
  FPM_KT_NUMBER3,     /* double[3] from a sequence of exactly 3 numbers */
  FPM_KT_INT,         /* int, decimal integer */
  FPM_KT_LONG,        /* long, decimal integer */
  FPM_KT_BOOL,        /* int 0/1 from exactly true/false */
  FPM_KT_ENUM,        /* one of choices[], stored by set_enum */
  FPM_KT_LABEL,       /* char[size], any string without control characters */
  FPM_KT_AUTO_NUMBER, /* double, or the word (auto, or .word) that sets the int at flag_offset */
  FPM_KT_NUMBER_OR3   /* double[3] from one number (all three) or a sequence of 3 */
} fpm_key_type;

typedef enum { FPM_BD_NONE, FPM_BD_INCL, FPM_BD_EXCL } fpm_bound_kind;

typedef struct {
  fpm_bound_kind kind;
  double value;
} fpm_bound;

typedef struct {
  const char *section;
  const char *name;
  fpm_key_type type;
  size_t offset;              /* offsetof(fpm_params, field) */
  size_t flag_offset;         /* AUTO_NUMBER: the int set to 1 by 'auto' */
  size_t size;                /* LABEL: capacity in bytes, NUL included */
  fpm_bound lo, hi;           /* numbers (after the YAML value, before scale) */
  double scale;               /* params value = YAML value * scale (deg -> rad) */
  const char *unit;           /* unit in the YAML file, "" for none */
  const char *const *choices; /* ENUM: NULL-terminated */
  int (*get_enum)(const fpm_params *p);
  void (*set_enum)(fpm_params *p, int choice);
  const char *def;  /* YAML text of the default; NULL = required */
  const char *help; /* one line, with its source (Table / docs/model.md §) */
  const char *word; /* AUTO_NUMBER: the word instead of a number (NULL: auto) */
  int optional;     /* 1: written by fpm_config_write_yaml only when not at its
                             default (the servo keys of docs/servo.md §6, so that the
                             paper's results stay byte-identical) */
} fpm_key;

/* Number of keys in the table (checked against the table at compile time). */
enum { FPM_NKEYS = 61 };

/* The sections, in file order, NULL-terminated. */
enum { FPM_NSECTIONS = 8 };
extern const char *const fpm_sections[FPM_NSECTIONS + 1];

/* The key table, grouped by section in fpm_sections order. */
extern const fpm_key fpm_keys[];

/* Index of section.key in fpm_keys, or -1. */
int fpm_key_find(const char *section, const char *name);

/* Index of a section in fpm_sections, or -1. */
int fpm_section_find(const char *section);

/* "manipulator, link, ...": the section names, for messages. */
void fpm_section_names(char *buf, size_t size);

/* "a, b, c": the names of the keys of a section, for messages. */
void fpm_section_keys(const char *section, char *buf, size_t size);

/* What a key's value must be, e.g. "a number > 0 [m]". */
void fpm_key_describe(const fpm_key *k, char *buf, size_t size);

/* The strict scalar rules of this file, for the other YAML readers (study
 * and problem files): 1 and *x set if V is a plain decimal number that is
 * finite (fpm_scalar_number) or a plain decimal integer that fits a long
 * (fpm_scalar_long); 0 otherwise. */
int fpm_scalar_number(const fpm_ynode *v, double *x);
int fpm_scalar_long(const fpm_ynode *v, long *x);

/* Check VALUE strictly against key K and store it (converted) in P.  On a
 * bad value: FPM_ERR_CONFIG with "LOC: section.key: expected WHAT, got
 * 'VALUE'" in err. */
fpm_status fpm_key_store(const fpm_key *k, const fpm_ynode *value, fpm_params *p, fpm_error *err);

/* Print the YAML value of key K in P (no newline) so that fpm_key_store
 * reads back the identical field.  Returns a negative number on a write
 * error. */
int fpm_key_print(const fpm_key *k, const fpm_params *p, FILE *f);

/* 1 if key K has the same value in P and Q (as printed). */
int fpm_key_same(const fpm_key *k, const fpm_params *p, const fpm_params *q);

#endif
