/* crtp_link: how CRTP packets reach a Crazyflie. One interface, two URIs:
 *   udp://A.B.C.D:PORT   one packet per datagram, header byte then payload (cflib's udpdriver,
 *                        CrazySim, cfsim-fakecf); the socket is connected, so a closed port shows.
 *   radio://0/80/2M/E7E7E7E7E7  a Crazyradio USB dongle (crtp_radio.h; needs libusb).
 * send and recv may be called from two threads at once (one sender, one receiver). */
#ifndef CRTP_LINK_H
#define CRTP_LINK_H

#include <stddef.h>

#include "crtp.h"

#define CRTP_LINK_REFUSED (-2) /* recv: the peer's port is closed (ICMP port unreachable) */

typedef struct crtp_link crtp_link;
struct crtp_link {
  /* 0, or -1 (errno) */
  int (*send)(crtp_link *l, const crtp_packet *p);
  /* one packet within timeout_s: 1, 0 on timeout (malformed datagrams are counted and skipped),
   * CRTP_LINK_REFUSED, or -1 (errno) */
  int (*recv)(crtp_link *l, crtp_packet *p, double timeout_s);
  void (*close)(crtp_link *l);
  char uri[96];
  int fd;
  unsigned long malformed; /* datagrams that were no CRTP packet */
  void *impl;              /* the link's own state (radio) */
};

/* Opens the link named by uri into *out. 0, or -1 with err saying what was wrong with the URI or
 * why this kind of link is not available. */
int crtp_link_open(const char *uri, crtp_link *out, char *err, size_t errlen);

#endif
