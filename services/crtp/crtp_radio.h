/* crtp_radio: a CRTP link through a Crazyradio (PA) USB dongle, radio://INDEX/CHANNEL/RATE[/ADDR]
 * (radio://0/80/2M/E7E7E7E7E7).
 *
 * The dongle's USB protocol: vendor 0x1915, product 0x7777. Vendor control requests (host to
 * device) configure the nRF24 radio; a CRTP packet goes out on bulk endpoint 0x01 and the answer
 * comes back on bulk endpoint 0x81 as [status, ack payload...] (status bit 0: the Crazyflie
 * acknowledged; bits 4..7: retransmissions). The Crazyflie's packets ride on those ack payloads,
 * so a host with nothing to send polls with the null packet (0xFF).
 *
 * The USB access is a small table of operations: libusb in the program, a scripted fake in the
 * tests. No Crazyradio was available when this was written: the driver is tested against that
 * fake only. */
#ifndef CRTP_RADIO_H
#define CRTP_RADIO_H

#include <stddef.h>
#include <stdint.h>

#include "crtp_link.h"

#define CRTP_RADIO_VENDOR 0x1915
#define CRTP_RADIO_PRODUCT 0x7777
enum {
  CRTP_RADIO_SET_CHANNEL = 0x01,   /* wValue: channel 0..125 */
  CRTP_RADIO_SET_ADDRESS = 0x02,   /* data: the 5 address bytes */
  CRTP_RADIO_SET_DATA_RATE = 0x03, /* wValue: 0 250 kbit/s, 1 1 Mbit/s, 2 2 Mbit/s */
  CRTP_RADIO_SET_POWER = 0x04,     /* wValue: 0 -18 dBm .. 3 0 dBm */
  CRTP_RADIO_SET_ARD = 0x05,       /* wValue: 0x80 | ack payload bytes to wait for */
  CRTP_RADIO_SET_ARC = 0x06,       /* wValue: automatic retransmissions */
  CRTP_RADIO_ACK_ENABLE = 0x10     /* wValue: 1 */
};
#define CRTP_RADIO_EP_OUT 0x01
#define CRTP_RADIO_EP_IN 0x81

typedef struct {
  int index;          /* which dongle, 0 = the first found */
  int channel;        /* 0..125: 2400 + channel MHz */
  int rate;           /* 0 250K, 1 1M, 2 2M */
  uint8_t address[5]; /* as written in the URI, first byte first */
} crtp_radio_uri;

/* radio://INDEX/CHANNEL/RATE[/ADDRESS]; ADDRESS is 10 hex digits (default E7E7E7E7E7). */
int crtp_radio_parse(const char *uri, crtp_radio_uri *out, char *err, size_t errlen);

typedef struct {
  /* the index-th dongle, opened and claimed; NULL with err */
  void *(*open)(void *ctx, int index, char *err, size_t errlen);
  /* a vendor control request to the device; 0 or -1 */
  int (*control)(void *dev, uint8_t request, uint16_t value, const uint8_t *data, uint16_t len);
  /* a bulk transfer on endpoint; bytes moved, or -1 (a timeout moves 0) */
  int (*bulk)(void *dev, uint8_t endpoint, uint8_t *data, int len, unsigned timeout_ms);
  void (*close)(void *dev);
  void *ctx;
} crtp_usb_ops;

/* The libusb operations; NULL when this build has no libusb. */
const crtp_usb_ops *crtp_radio_libusb(void);

/* Opens a radio link with the given USB operations (configures channel, rate, address,
 * acknowledgements and retransmissions). 0, or -1 with err. */
int crtp_radio_open(const char *uri, const crtp_usb_ops *ops, crtp_link *out, char *err,
                    size_t errlen);

#endif
