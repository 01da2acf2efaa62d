/* gw_udp: the datagram link of the gateway and the device: IPv4 addresses written
 * udp://A.B.C.D:PORT, sockets, and receiving with a deadline. No DDS, no CBOR. */
#ifndef GW_UDP_H
#define GW_UDP_H

#include <netinet/in.h>
#include <stddef.h>
#include <stdint.h>

typedef struct {
  struct sockaddr_in sa;
  char text[48]; /* "udp://127.0.0.1:9310", for messages */
} gw_udp_addr;

/* Parses "udp://A.B.C.D:PORT" (or "A.B.C.D:PORT"); a numeric IPv4 address (no name lookup) and
 * a port 1..65535. Returns 0, or -1 with err. */
int gw_udp_parse(const char *spec, gw_udp_addr *out, char *err, size_t errlen);
/* Formats an address as "udp://A.B.C.D:PORT". */
void gw_udp_format(const struct sockaddr_in *sa, char *out, size_t outlen);

/* A socket that talks to peer only (connected, so an unreachable peer shows up as
 * ECONNREFUSED); a socket bound to local. Return the descriptor, or -1 with err. */
int gw_udp_connect(const gw_udp_addr *peer, char *err, size_t errlen);
int gw_udp_bind(const gw_udp_addr *local, char *err, size_t errlen);

/* Sends one datagram (to `to`, or the connected peer when NULL). 0, or -1 (errno). */
int gw_udp_send(int fd, const uint8_t *data, size_t len, const struct sockaddr_in *to);

/* Waits up to timeout_s (0: only what is already there) for one datagram. Returns its length
 * (> 0), 0 on timeout, GW_UDP_UNREADABLE for a datagram that cannot be a message (empty, or larger
 * than cap; dropped), or -1 with errno (ECONNREFUSED: the peer's port is closed). from may be NULL.
 */
#define GW_UDP_UNREADABLE (-2)
long gw_udp_recv(int fd, uint8_t *buf, size_t cap, double timeout_s, struct sockaddr_in *from);

#endif
