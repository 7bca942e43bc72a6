/* test_sockets.c — fpm_loopback_nodelay (src/base/sockets.c): it turns
 * Nagle off on both ends of a connected loopback TCP pair, and on nothing
 * else: not on a listening socket, an unconnected TCP socket, a Unix
 * socket pair or a regular file. */
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cmocka.h>

#include "flexpm/sockets.h"

static int nodelay(int fd)
{
  int v = -1;
  socklen_t len = sizeof v;
  assert_int_equal(getsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &v, &len), 0);
  return v != 0;
}

static void test_loopback_pair_only(void **state)
{
  (void)state;
  struct sockaddr_in a;
  socklen_t len = sizeof a;
  memset(&a, 0, sizeof a);
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  int lst = socket(AF_INET, SOCK_STREAM, 0), cli = socket(AF_INET, SOCK_STREAM, 0),
      idle = socket(AF_INET, SOCK_STREAM, 0), ux[2];
  assert_true(lst >= 0 && cli >= 0 && idle >= 0);
  assert_int_equal(bind(lst, (struct sockaddr *)&a, sizeof a), 0);
  assert_int_equal(listen(lst, 1), 0);
  assert_int_equal(getsockname(lst, (struct sockaddr *)&a, &len), 0);
  assert_int_equal(connect(cli, (struct sockaddr *)&a, sizeof a), 0);
  int srv = accept(lst, NULL, NULL);
  assert_true(srv >= 0);
  assert_int_equal(socketpair(AF_UNIX, SOCK_STREAM, 0, ux), 0);
  int file = open("/proc/self/stat", O_RDONLY);
  assert_true(file >= 0);

  /* Nagle is on by default: the test would pass for nothing otherwise. */
  assert_false(nodelay(cli));
  assert_false(nodelay(srv));
  assert_true(fpm_is_loopback_tcp(cli) && fpm_is_loopback_tcp(srv));
  assert_false(fpm_is_loopback_tcp(lst));
  assert_false(fpm_is_loopback_tcp(idle));
  assert_false(fpm_is_loopback_tcp(ux[0]));
  assert_false(fpm_is_loopback_tcp(file));
  assert_false(fpm_is_loopback_tcp(-1));

  assert_int_equal(fpm_loopback_nodelay(), 2);
  assert_true(nodelay(cli));
  assert_true(nodelay(srv));
  assert_false(nodelay(lst));
  assert_false(nodelay(idle));

  close(file);
  close(ux[0]);
  close(ux[1]);
  close(srv);
  close(idle);
  close(cli);
  close(lst);
}

int main(void)
{
  const struct CMUnitTest tests[] = {cmocka_unit_test(test_loopback_pair_only)};
  return cmocka_run_group_tests(tests, NULL, NULL);
}
