#include "gw_udp.h"

#include <arpa/inet.h>
#include <errno.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

int gw_udp_parse(const char *spec, gw_udp_addr *out, char *err, size_t errlen) {
  memset(out, 0, sizeof *out);
  const char *s = strncmp(spec, "udp://", 6) == 0 ? spec + 6 : spec;
  const char *colon = strrchr(s, ':');
  char host[32];
  if (!colon || colon == s || (size_t)(colon - s) >= sizeof host) {
    snprintf(err, errlen, "device address '%s': expected udp://A.B.C.D:PORT", spec);
    return -1;
  }
  memcpy(host, s, (size_t)(colon - s));
  host[colon - s] = '\0';
  char *end = NULL;
  errno = 0;
  long port = strtol(colon + 1, &end, 10);
  if (errno || !colon[1] || *end || port < 1 || port > 65535) {
    snprintf(err, errlen, "device address '%s': port must be 1..65535", spec);
    return -1;
  }
  out->sa.sin_family = AF_INET;
  out->sa.sin_port = htons((uint16_t)port);
  if (inet_pton(AF_INET, host, &out->sa.sin_addr) != 1) {
    snprintf(err, errlen, "device address '%s': '%s' is not a numeric IPv4 address", spec, host);
    return -1;
  }
  gw_udp_format(&out->sa, out->text, sizeof out->text);
  return 0;
}

void gw_udp_format(const struct sockaddr_in *sa, char *out, size_t outlen) {
  char host[INET_ADDRSTRLEN] = "?";
  inet_ntop(AF_INET, &sa->sin_addr, host, sizeof host);
  snprintf(out, outlen, "udp://%s:%u", host, (unsigned)ntohs(sa->sin_port));
}

static int open_socket(const gw_udp_addr *a, int connect_it, char *err, size_t errlen) {
  int fd = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    snprintf(err, errlen, "socket: %s", strerror(errno));
    return -1;
  }
  int rc = connect_it ? connect(fd, (const struct sockaddr *)&a->sa, sizeof a->sa)
                      : bind(fd, (const struct sockaddr *)&a->sa, sizeof a->sa);
  if (rc != 0) {
    snprintf(err, errlen, "%s %s: %s", connect_it ? "connect to" : "bind to", a->text,
             strerror(errno));
    close(fd);
    return -1;
  }
  return fd;
}

int gw_udp_connect(const gw_udp_addr *peer, char *err, size_t errlen) {
  return open_socket(peer, 1, err, errlen);
}

int gw_udp_bind(const gw_udp_addr *local, char *err, size_t errlen) {
  return open_socket(local, 0, err, errlen);
}

int gw_udp_send(int fd, const uint8_t *data, size_t len, const struct sockaddr_in *to) {
  ssize_t n = to ? sendto(fd, data, len, 0, (const struct sockaddr *)to, sizeof *to)
                 : send(fd, data, len, 0);
  return n == (ssize_t)len ? 0 : -1;
}

long gw_udp_recv(int fd, uint8_t *buf, size_t cap, double timeout_s, struct sockaddr_in *from) {
  struct pollfd pfd = {fd, POLLIN, 0};
  int ms = timeout_s <= 0 ? 0 : (int)(timeout_s * 1000.0 + 0.999);
  int ready = poll(&pfd, 1, ms);
  if (ready < 0) return errno == EINTR ? 0 : -1;
  if (ready == 0) return 0;
  socklen_t fl = sizeof *from;
  /* MSG_TRUNC: the datagram's real length, so one larger than cap is seen, not cut */
  ssize_t n =
      recvfrom(fd, buf, cap, MSG_TRUNC | MSG_DONTWAIT, (struct sockaddr *)from, from ? &fl : NULL);
  if (n < 0) return errno == EAGAIN || errno == EINTR ? 0 : -1;
  if ((size_t)n > cap) return GW_UDP_UNREADABLE;
  if (n == 0) return GW_UDP_UNREADABLE; /* an empty datagram carries no message either */
  return (long)n;
}
