/* args.c — option parsing and config loading shared by the commands. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "flexpm/files.h"
#include "flexpm/results.h"

const char *fpm_cli_cut(const char *s, char buf[FPM_CLI_CUT])
{
  enum { KEEP = 64 };
  size_t n = strlen(s), k;
  for (k = 0; k < n && k < (n > 96 ? KEEP : n); k++)
    buf[k] = (unsigned char)s[k] < 0x20 || s[k] == 0x7f ? '?' : s[k];
  buf[k] = '\0';
  if (k < n) snprintf(buf + k, FPM_CLI_CUT - k, "... (%zu bytes)", n);
  return buf;
}

static int usage_error(const char *cmd, const char *usage, const char *fmt, const char *arg)
{
  char cut[FPM_CLI_CUT];
  fprintf(stderr, "flexpm %s: ", cmd);
  fprintf(stderr, fmt, fpm_cli_cut(arg, cut));
  fprintf(stderr, "\nusage: %s\n", usage);
  return 2;
}

/* The positional argument's name as the usage text spells it ("CONFIG",
 * "STUDY"): the word after "flexpm CMD ". */
static const char *positional_name(const char *usage, const char *cmd, int *len)
{
  char head[64];
  snprintf(head, sizeof head, "flexpm %s ", cmd);
  const char *p = strstr(usage, head);
  if (!p) {
    *len = 6;
    return "CONFIG";
  }
  p += strlen(head);
  *len = (int)strcspn(p, " \n[");
  return p;
}

int fpm_cli_parse(int argc, char **argv, const char *cmd, const char *usage, int opts,
                  fpm_cli_args *a)
{
  memset(a, 0, sizeof *a);
  for (int k = 1; k < argc; k++) {
    const char *s = argv[k];
    if (!strcmp(s, "--help") || !strcmp(s, "-h")) return 0;
    if (!strcmp(s, "--set") || !strncmp(s, "--set=", 6)) {
      const char *v = s[5] == '=' ? s + 6 : (k + 1 < argc ? argv[++k] : NULL);
      if (!v) return usage_error(cmd, usage, "%s needs a section.key=value argument", "--set");
      if (a->nsets == FPM_CLI_MAX_SETS)
        return usage_error(cmd, usage, "too many --set options (at most %s)", "256");
      a->sets[a->nsets++] = v;
    } else if ((opts & FPM_OPT_OUTDIR) && !strcmp(s, "-o")) {
      if (k + 1 >= argc) return usage_error(cmd, usage, "%s needs a directory", "-o");
      a->outdir = argv[++k];
      if (!a->outdir[0])
        return usage_error(cmd, usage, "%s needs a non-empty output directory name", "-o");
    } else if ((opts & FPM_OPT_JSON) && !strcmp(s, "--json")) {
      a->json = 1;
    } else if ((opts & FPM_OPT_QUIET) && !strcmp(s, "--quiet")) {
      a->quiet = 1;
    } else if (s[0] == '-' && s[1] != '\0') {
      return usage_error(cmd, usage, "unknown option '%s'", s);
    } else if (a->config_path) {
      return usage_error(cmd, usage, "unexpected argument '%s'", s);
    } else {
      a->config_path = s;
    }
  }
  if (!a->config_path) {
    char what[80];
    int n;
    const char *name = positional_name(usage, cmd, &n);
    snprintf(what, sizeof what, "%.*s", n, name);
    return usage_error(cmd, usage, "missing %s argument", what);
  }
  return -1;
}

int fpm_cli_load_config(const fpm_cli_args *a, fpm_config **cfg)
{
  fpm_error err;
  fpm_error_clear(&err);
  fpm_status st = fpm_config_load(a->config_path, a->sets, a->nsets, cfg, &err);
  if (st != FPM_OK) {
    fprintf(stderr, "flexpm: error: %s\n", err.msg);
    return fpm_status_exit_code(st == FPM_ERR_IO ? FPM_ERR_CONFIG : st);
  }
  return 0;
}

int fpm_cli_fail(const char *cmd, fpm_status st, const fpm_error *err)
{
  fprintf(stderr, "flexpm %s: error: %s\n", cmd, err && err->msg[0] ? err->msg : fpm_strerror(st));
  return fpm_status_exit_code(st);
}

int fpm_cli_begin(const fpm_cli_command *c, int argc, char **argv, fpm_cli_args *a,
                  fpm_config **cfg)
{
  int rc = fpm_cli_parse(argc, argv, c->name, c->usage, c->opts, a);
  if (rc == 0) {
    printf("usage: %s\n\n%s", c->usage, c->help);
    return 0;
  }
  if (rc > 0) return rc;
  rc = fpm_cli_load_config(a, cfg);
  return rc ? rc : -1;
}

int fpm_cli_has_help(int argc, char **argv)
{
  for (int k = 1; k < argc; k++)
    if (!strcmp(argv[k], "--help") || !strcmp(argv[k], "-h")) return 1;
  return 0;
}

int fpm_cli_take(const char *cmd, int *argc, char **argv, const char *name, int has_value,
                 const char **value)
{
  int found = 0, n = 1;
  size_t len = strlen(name);
  for (int k = 1; k < *argc; k++) {
    const char *a = argv[k];
    int eq = has_value && !strncmp(a, name, len) && a[len] == '=';
    if (strcmp(a, name) != 0 && !eq) {
      argv[n++] = argv[k];
      continue;
    }
    if (found) {
      fprintf(stderr, "flexpm %s: %s is given twice\n", cmd, name);
      return -1;
    }
    if (eq) {
      *value = a + len + 1;
    } else if (has_value) {
      if (k + 1 >= *argc) {
        fprintf(stderr, "flexpm %s: %s needs a value\n", cmd, name);
        return -1;
      }
      *value = argv[++k];
    }
    found = 1;
  }
  *argc = n;
  return found;
}

int fpm_cli_parse_list(const char *cmd, const char *list, int (*find)(const char *), int *out,
                       int max, const char *what)
{
  int n = 0;
  const char *s = list;
  while (*s) {
    const char *e = strchr(s, ',');
    size_t len = e ? (size_t)(e - s) : strlen(s);
    char name[96], cut[FPM_CLI_CUT];
    if (len == 0 || len >= sizeof name || n == max) {
      fprintf(stderr, "flexpm %s: bad %s list '%s'\n", cmd, what, fpm_cli_cut(list, cut));
      return -1;
    }
    memcpy(name, s, len);
    name[len] = '\0';
    int id = find(name);
    if (id < 0) {
      fprintf(stderr, "flexpm %s: unknown %s '%s' (see flexpm %s --help)\n", cmd, what, name, cmd);
      return -1;
    }
    for (int j = 0; j < n; j++)
      if (out[j] == id) {
        fprintf(stderr, "flexpm %s: %s '%s' is listed twice\n", cmd, what, name);
        return -1;
      }
    out[n++] = id;
    s += len + (e ? 1 : 0);
    if (e && !*s) {
      fprintf(stderr, "flexpm %s: bad %s list '%s' (ends with a comma)\n", cmd, what,
              fpm_cli_cut(list, cut));
      return -1;
    }
  }
  if (n == 0) fprintf(stderr, "flexpm %s: empty %s list\n", cmd, what);
  return n ? n : -1;
}

char *fpm_cli_outdir(const char *cmd, const char *given, const char *name)
{
  char *dir = given ? fpm_path_printf("%s", given) : fpm_path_printf("results/%s", name);
  fpm_error err;
  if (!dir) {
    fprintf(stderr, "flexpm %s: error: out of memory\n", cmd);
    return NULL;
  }
  for (size_t len = strlen(dir); len > 1 && dir[len - 1] == '/'; len--)
    dir[len - 1] = '\0'; /* "dir/" prints as "dir", not "dir//" */
  if (fpm_results_check_path(dir, &err) != FPM_OK) {
    fprintf(stderr, "flexpm %s: error: -o: %s\n", cmd, err.msg);
    free(dir);
    return NULL;
  }
  return dir;
}

int fpm_cli_claim(const char *cmd, const char *dir, fpm_results_kind kind, fpm_claim **c)
{
  fpm_error err;
  fpm_status s = fpm_results_claim(dir, kind, c, &err);
  return s == FPM_OK ? 0 : fpm_cli_fail(cmd, s, &err);
}
