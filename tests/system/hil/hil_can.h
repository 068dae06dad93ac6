/* hil_can: the CAN_RAW socket set-up the bench's player and recorder share
 * (socket, then the caller's options, then the bind to an interface). Each
 * failure is printed to stderr prefixed with the program's name. */
#ifndef GRIPD_HIL_CAN_H
#define GRIPD_HIL_CAN_H

/* A blocking CAN_RAW socket, or -1 (printed). */
int hil_can_socket(const char *prog);

/* Binds fd to interface ifname. Returns fd, or -1 (printed) with fd closed. */
int hil_can_bind(int fd, const char *ifname, const char *prog);

#endif
