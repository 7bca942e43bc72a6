/* sockets.c — TCP_NODELAY on the loopback TCP connections of this process
 * (flexpm/sockets.h). */
#define _DEFAULT_SOURCE /* dirfd */
#include "flexpm/sockets.h"

#include <dirent.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <stdlib.h>
#include <sys/socket.h>

int fpm_is_loopback_tcp(int fd)
{
  struct sockaddr_storage a;
  int type = 0;
  socklen_t len = sizeof a, tlen = sizeof type;
  if (getsockopt(fd, SOL_SOCKET, SO_TYPE, &type, &tlen) != 0 || type != SOCK_STREAM) return 0;
  if (getpeername(fd, (struct sockaddr *)&a, &len) != 0) return 0;
  if (a.ss_family == AF_INET)
    return (ntohl(((const struct sockaddr_in *)&a)->sin_addr.s_addr) >> 24) == 127;
  if (a.ss_family == AF_INET6) {
    const struct in6_addr *x = &((const struct sockaddr_in6 *)&a)->sin6_addr;
    return IN6_IS_ADDR_LOOPBACK(x) || (IN6_IS_ADDR_V4MAPPED(x) && x->s6_addr[12] == 127);
  }
  return 0;
}

int fpm_loopback_nodelay(void)
{
  DIR *d = opendir("/proc/self/fd");
  if (!d) return -1;
  struct dirent *e;
  int n = 0, one = 1;
  while ((e = readdir(d)) != NULL) {
    char *end;
    long fd = strtol(e->d_name, &end, 10);
    if (end == e->d_name || *end || fd == dirfd(d) || !fpm_is_loopback_tcp((int)fd)) continue;
    n += setsockopt((int)fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one) == 0;
  }
  closedir(d);
  return n;
}
