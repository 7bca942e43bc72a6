/* claim.c — the results directory (results.h): its path checked before
 * anything is made, mkdir -p, and a claim for the length of a run — an
 * exclusive flock on the directory itself (no lock file to leave behind),
 * refused while another flexpm holds it or when the directory holds the
 * results of another kind of run — after which the remains of a run that
 * was killed outright are cleaned up. */
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include "flexpm/files.h"
#include "flexpm/results.h"

/* ---- the output directory ---------------------------------------------------- */

/* The longest name flexpm adds below an output directory (a point's
 * folder, a temporary's suffix): a directory that leaves less room than
 * this for them is refused before anything is made. */
#define FPM_RESULTS_ROOM 64

fpm_status fpm_results_check_path(const char *dir, fpm_error *err)
{
  size_t len = strlen(dir), part = 0;
  if (len == 0)
    return fpm_error_set(err, FPM_ERR_CONFIG, -1, 0, "the output directory name is empty");
  if (len + FPM_RESULTS_ROOM >= PATH_MAX)
    return fpm_error_set(err, FPM_ERR_CONFIG, -1, 0,
                         "the output directory '%.60s...' is %zu bytes long; flexpm needs it "
                         "below %d bytes (PATH_MAX %d less room for the files it writes)",
                         dir, len, PATH_MAX - FPM_RESULTS_ROOM, PATH_MAX);
  for (const char *s = dir;; s++) {
    if (*s == '/' || *s == '\0') {
      if (part > NAME_MAX)
        return fpm_error_set(err, FPM_ERR_CONFIG, -1, 0,
                             "the output directory '%.60s...' has a component of %zu bytes; at "
                             "most %d bytes each",
                             dir, part, NAME_MAX);
      part = 0;
      if (!*s) break;
    } else {
      part++;
    }
  }
  return FPM_OK;
}

fpm_status fpm_results_mkdir(const char *dir, fpm_error *err)
{
  fpm_status st = fpm_results_check_path(dir, err);
  if (st != FPM_OK) return st;
  size_t len = strlen(dir);
  char *buf = malloc(len + 1);
  if (!buf) return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
  memcpy(buf, dir, len + 1);
  for (size_t k = 1; st == FPM_OK && k <= len; k++) {
    if (buf[k] != '/' && buf[k] != '\0') continue;
    char c = buf[k];
    buf[k] = '\0';
    if (mkdir(buf, 0777) != 0 && errno != EEXIST)
      st = fpm_error_set(err, FPM_ERR_IO, -1, 0, "cannot create directory '%s': %s", buf,
                         strerror(errno));
    buf[k] = c;
  }
  free(buf);
  struct stat sb;
  if (st == FPM_OK && (stat(dir, &sb) != 0 || !S_ISDIR(sb.st_mode)))
    st = fpm_error_set(err, FPM_ERR_IO, -1, 0, "'%s' is not a directory", dir);
  return st;
}

/* NAME ends in ".tmp.XXXXXX" or ".old.XXXXXX" (what this file makes):
 * returns the length of the target's name, or 0. */
static size_t stale_target(const char *name)
{
  size_t n = strlen(name);
  if (n < 12) return 0;
  const char *s = name + n - 11;
  if (strncmp(s, ".tmp.", 5) != 0 && strncmp(s, ".old.", 5) != 0) return 0;
  for (int k = 5; k < 11; k++)
    if (!((s[k] >= 'A' && s[k] <= 'Z') || (s[k] >= 'a' && s[k] <= 'z') ||
          (s[k] >= '0' && s[k] <= '9')))
      return 0;
  return n - 11;
}

/* Remove what an earlier run killed outright left in DIR: temporaries
 * (*.tmp.XXXXXX), and moved-aside old files (*.old.XXXXXX), which go back
 * where their target is missing.  For a directory this process holds. */
static void clean_stale(const char *dir)
{
  DIR *d = opendir(dir);
  struct dirent *e;
  while (d && (e = readdir(d))) {
    size_t n = stale_target(e->d_name);
    char *path = n ? fpm_path_printf("%s/%s", dir, e->d_name) : NULL;
    char *target = n ? fpm_path_printf("%s/%.*s", dir, (int)n, e->d_name) : NULL;
    struct stat sb;
    if (path && target && lstat(path, &sb) == 0 && S_ISREG(sb.st_mode)) {
      /* An old file whose new one never arrived goes back (if its name
       * says where). */
      if (e->d_name[n + 1] == 'o' && strncmp(e->d_name, FPM_ATOMIC_LONG, n) != 0 &&
          lstat(target, &sb) != 0)
        rename(path, target);
      else
        unlink(path);
    }
    free(path);
    free(target);
  }
  if (d) closedir(d);
}

/* ---- the claim ----------------------------------------------------------------- */

struct fpm_claim {
  int fd; /* the directory, flock'ed */
  char *dir;
  int created; /* made by this claim: removed again if left empty */
};

static const struct {
  const char *file;
  fpm_results_kind kind;
} marks[] = {
  {"study.db", FPM_RESULTS_STUDY},          {"optimum.json", FPM_RESULTS_STUDY},
  {"sweep.db", FPM_RESULTS_SWEEP},          {"sweep.json", FPM_RESULTS_SWEEP},
  {"summary.json", FPM_RESULTS_SIMULATION},
};

static const char *const kind_cmd[] = {"", "flexpm simulate", "flexpm optimize", "flexpm sweep",
                                       "flexpm reproduce"};

/* What DIR holds (fpm_results_kind); *mark (if not NULL) gets the file
 * that told. */
static fpm_results_kind results_kind_of(const char *dir, const char **mark)
{
  for (size_t k = 0; k < sizeof marks / sizeof marks[0]; k++) {
    char *p = fpm_path_printf("%s/%s", dir, marks[k].file);
    struct stat sb;
    int here = p && lstat(p, &sb) == 0;
    free(p);
    if (here) {
      if (mark) *mark = marks[k].file;
      return marks[k].kind;
    }
  }
  return FPM_RESULTS_ANY;
}

fpm_status fpm_results_claim(const char *dir, fpm_results_kind kind, fpm_claim **out,
                             fpm_error *err)
{
  *out = NULL;
  struct stat sb;
  int existed = stat(dir, &sb) == 0;
  fpm_status st = fpm_results_mkdir(dir, err);
  if (st != FPM_OK) return st;
  fpm_claim *c = calloc(1, sizeof *c);
  if (!c || !(c->dir = strdup(dir))) {
    free(c);
    return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
  }
  c->created = !existed;
  c->fd = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (c->fd < 0) {
    st = fpm_error_set(err, FPM_ERR_IO, -1, 0, "cannot open the directory '%s': %s", dir,
                       strerror(errno));
  } else if (flock(c->fd, LOCK_EX | LOCK_NB) != 0) {
    st = errno == EWOULDBLOCK
      ? fpm_error_set(err, FPM_ERR_IO, -1, 0,
                      "'%s' is in use by another flexpm run (it holds the directory's "
                      "lock); wait for it to end, or choose another -o",
                      dir)
      : fpm_error_set(err, FPM_ERR_IO, -1, 0, "cannot lock the directory '%s': %s", dir,
                      strerror(errno));
  } else {
    const char *mark = NULL;
    fpm_results_kind has = results_kind_of(dir, &mark);
    if (kind != FPM_RESULTS_ANY && has != FPM_RESULTS_ANY && has != kind)
      st = fpm_error_set(err, FPM_ERR_CONFIG, -1, 0,
                         "'%s' holds the results of %s (%s); %s would mix its results with "
                         "them: choose another -o",
                         dir, kind_cmd[has], mark, kind_cmd[kind]);
  }
  if (st != FPM_OK) {
    fpm_results_release(c, 0);
    return st;
  }
  clean_stale(dir);
  *out = c;
  return FPM_OK;
}

void fpm_results_release(fpm_claim *c, int ok)
{
  if (!c) return;
  if (c->fd >= 0) close(c->fd);         /* releases the flock */
  if (!ok && c->created) rmdir(c->dir); /* only if still empty */
  free(c->dir);
  free(c);
}
