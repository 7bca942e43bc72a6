/* sockets.h — TCP_NODELAY on a process's loopback TCP connections.
 *
 * Under mpirun, Open MPI's ranks talk to the local PMIx server over a
 * loopback TCP socket that PMIx 4 leaves with Nagle's algorithm on; a small
 * message queued behind an unacknowledged one then waits for the server's
 * delayed ACK (40 ms on Linux), which made MPI_Finalize take 48 ms instead
 * of 6 (docs/sweeps.md#mpi).  fpm_loopback_nodelay turns Nagle off on every
 * connected TCP socket of this process whose peer is a loopback address,
 * and leaves every other descriptor alone.
 */
#ifndef FLEXPM_SOCKETS_H
#define FLEXPM_SOCKETS_H

/* 1 if fd is a connected TCP socket whose peer is 127.0.0.0/8 or ::1 (or
 * an IPv4-mapped loopback address). */
int fpm_is_loopback_tcp(int fd);

/* TCP_NODELAY on every such socket of this process (read from
 * /proc/self/fd); the number set, or -1 without /proc. */
int fpm_loopback_nodelay(void);

#endif
