#include "crtp_link.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "crtp_radio.h"
#include "gw_udp.h"

static int udp_send(crtp_link *l, const crtp_packet *p) {
  uint8_t buf[CRTP_MAX_PACKET];
  size_t n = crtp_encode(p, buf, sizeof buf);
  if (n == 0) {
    errno = EMSGSIZE;
    return -1;
  }
  return gw_udp_send(l->fd, buf, n, NULL);
}

static int udp_recv(crtp_link *l, crtp_packet *p, double timeout_s) {
  uint8_t buf[64];
  long n = gw_udp_recv(l->fd, buf, sizeof buf, timeout_s, NULL);
  if (n == 0) return 0;
  if (n < 0 && n != GW_UDP_UNREADABLE) return errno == ECONNREFUSED ? CRTP_LINK_REFUSED : -1;
  if (n == GW_UDP_UNREADABLE || crtp_decode(buf, (size_t)n, p) != 0) {
    l->malformed++;
    return 0;
  }
  return 1;
}

static void udp_close(crtp_link *l) {
  if (l->fd >= 0) close(l->fd);
  l->fd = -1;
}

int crtp_link_open(const char *uri, crtp_link *out, char *err, size_t errlen) {
  memset(out, 0, sizeof *out);
  out->fd = -1;
  snprintf(out->uri, sizeof out->uri, "%s", uri);
  if (strncmp(uri, "udp://", 6) == 0) {
    gw_udp_addr peer;
    if (gw_udp_parse(uri, &peer, err, errlen) != 0) return -1;
    if ((out->fd = gw_udp_connect(&peer, err, errlen)) < 0) return -1;
    out->send = udp_send;
    out->recv = udp_recv;
    out->close = udp_close;
    return 0;
  }
  if (strncmp(uri, "radio://", 8) == 0)
    return crtp_radio_open(uri, crtp_radio_libusb(), out, err, errlen);
  snprintf(err, errlen, "'%s': unknown link; expected udp://A.B.C.D:PORT or radio://...", uri);
  return -1;
}
