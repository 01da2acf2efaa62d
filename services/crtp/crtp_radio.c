/* crtp_radio: the Crazyradio link (see crtp_radio.h). */
#include "crtp_radio.h"

#include <errno.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define QUEUE_LEN 32
#define USB_TIMEOUT_MS 100
#define POLL_IDLE_NS 1000000L /* 1 ms between polls when the Crazyflie sends nothing */

typedef struct {
  const crtp_usb_ops *ops;
  void *dev;
  pthread_mutex_t mu; /* one USB exchange at a time: the sender and the receiver share it */
  crtp_packet queue[QUEUE_LEN];
  int head, count;
  unsigned long lost; /* packets the Crazyflie never acknowledged */
} radio;

int crtp_radio_parse(const char *uri, crtp_radio_uri *out, char *err, size_t errlen) {
  memset(out, 0, sizeof *out);
  memset(out->address, 0xE7, sizeof out->address);
  char rate[8] = "", addr[16] = "";
  int used = 0;
  int n = sscanf(uri, "radio://%d/%d/%7[^/]%n/%15s", &out->index, &out->channel, rate, &used, addr);
  if (n < 3 || (n == 3 && uri[used] != '\0')) {
    snprintf(err, errlen, "'%s': expected radio://INDEX/CHANNEL/RATE[/ADDRESS]", uri);
    return -1;
  }
  if (out->index < 0 || out->index > 15 || out->channel < 0 || out->channel > 125) {
    snprintf(err, errlen, "'%s': dongle index 0..15 and channel 0..125", uri);
    return -1;
  }
  if (strcmp(rate, "250K") == 0)
    out->rate = 0;
  else if (strcmp(rate, "1M") == 0)
    out->rate = 1;
  else if (strcmp(rate, "2M") == 0)
    out->rate = 2;
  else {
    snprintf(err, errlen, "'%s': data rate '%s', expected 250K, 1M or 2M", uri, rate);
    return -1;
  }
  if (n == 4) {
    if (strlen(addr) != 10) {
      snprintf(err, errlen, "'%s': the address is 10 hex digits (5 bytes)", uri);
      return -1;
    }
    for (int i = 0; i < 5; i++) {
      unsigned b;
      if (sscanf(addr + 2 * i, "%2x", &b) != 1) {
        snprintf(err, errlen, "'%s': address '%s' is not hexadecimal", uri, addr);
        return -1;
      }
      out->address[i] = (uint8_t)b;
    }
  }
  return 0;
}

/* Send bytes, read the answer; a packet the Crazyflie sent back on the ack is queued. */
static int exchange(radio *r, const uint8_t *bytes, size_t n) {
  uint8_t out[CRTP_MAX_PACKET], in[64];
  memcpy(out, bytes, n);
  pthread_mutex_lock(&r->mu);
  int rc = -1;
  if (r->ops->bulk(r->dev, CRTP_RADIO_EP_OUT, out, (int)n, USB_TIMEOUT_MS) != (int)n) goto out;
  int got = r->ops->bulk(r->dev, CRTP_RADIO_EP_IN, in, sizeof in, USB_TIMEOUT_MS);
  if (got < 0) goto out;
  rc = 0;
  if (got < 1 || !(in[0] & 1)) { /* no acknowledgement after the radio's retransmissions */
    r->lost++;
    goto out;
  }
  crtp_packet p;
  if (got > 1 && crtp_decode(in + 1, (size_t)got - 1, &p) == 0 && !crtp_is_null(&p) &&
      r->count < QUEUE_LEN)
    r->queue[(r->head + r->count++) % QUEUE_LEN] = p;
out:
  pthread_mutex_unlock(&r->mu);
  if (rc != 0) errno = EIO;
  return rc;
}

static int radio_send(crtp_link *l, const crtp_packet *p) {
  uint8_t buf[CRTP_MAX_PACKET];
  size_t n = crtp_encode(p, buf, sizeof buf);
  if (n == 0) {
    errno = EMSGSIZE;
    return -1;
  }
  return exchange(l->impl, buf, n);
}

static int pop(radio *r, crtp_packet *p) {
  pthread_mutex_lock(&r->mu);
  int have = r->count > 0;
  if (have) {
    *p = r->queue[r->head];
    r->head = (r->head + 1) % QUEUE_LEN;
    r->count--;
  }
  pthread_mutex_unlock(&r->mu);
  return have;
}

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int radio_recv(crtp_link *l, crtp_packet *p, double timeout_s) {
  radio *r = l->impl;
  static const uint8_t null_packet[1] = {0xFF};
  double deadline = now_s() + timeout_s;
  for (;;) {
    if (pop(r, p)) return 1;
    if (exchange(r, null_packet, 1) != 0) return -1; /* poll: the answer may carry a packet */
    if (pop(r, p)) return 1;
    if (now_s() >= deadline) return 0;
    struct timespec idle = {0, POLL_IDLE_NS};
    nanosleep(&idle, NULL);
  }
}

static void radio_close(crtp_link *l) {
  radio *r = l->impl;
  if (!r) return;
  r->ops->close(r->dev);
  pthread_mutex_destroy(&r->mu);
  free(r);
  l->impl = NULL;
}

int crtp_radio_open(const char *uri, const crtp_usb_ops *ops, crtp_link *out, char *err,
                    size_t errlen) {
  crtp_radio_uri u;
  if (crtp_radio_parse(uri, &u, err, errlen) != 0) return -1;
  if (!ops) {
    snprintf(err, errlen,
             "'%s': this build has no libusb (install libusb-1.0-0-dev and rebuild), so no "
             "Crazyradio",
             uri);
    return -1;
  }
  radio *r = calloc(1, sizeof *r);
  if (!r) {
    snprintf(err, errlen, "out of memory");
    return -1;
  }
  r->ops = ops;
  if (!(r->dev = ops->open(ops->ctx, u.index, err, errlen))) {
    free(r);
    return -1;
  }
  /* the radio as cflib sets it up: rate, channel, address, acks on, 3 retransmissions waiting
   * for a full 32-byte ack payload, full power */
  const struct {
    uint8_t request;
    uint16_t value;
    const uint8_t *data;
    uint16_t len;
    const char *what;
  } setup[] = {{CRTP_RADIO_SET_DATA_RATE, (uint16_t)u.rate, NULL, 0, "data rate"},
               {CRTP_RADIO_SET_CHANNEL, (uint16_t)u.channel, NULL, 0, "channel"},
               {CRTP_RADIO_SET_ADDRESS, 0, u.address, 5, "address"},
               {CRTP_RADIO_ACK_ENABLE, 1, NULL, 0, "acknowledgements"},
               {CRTP_RADIO_SET_ARC, 3, NULL, 0, "retransmissions"},
               {CRTP_RADIO_SET_ARD, 0x80 | 32, NULL, 0, "retransmission delay"},
               {CRTP_RADIO_SET_POWER, 3, NULL, 0, "power"}};
  for (size_t i = 0; i < sizeof setup / sizeof setup[0]; i++) {
    if (ops->control(r->dev, setup[i].request, setup[i].value, setup[i].data, setup[i].len) != 0) {
      snprintf(err, errlen, "'%s': the Crazyradio refused setting its %s", uri, setup[i].what);
      ops->close(r->dev);
      free(r);
      return -1;
    }
  }
  pthread_mutex_init(&r->mu, NULL);
  out->impl = r;
  out->send = radio_send;
  out->recv = radio_recv;
  out->close = radio_close;
  return 0;
}

/* ---- libusb ------------------------------------------------------------------------------- */

#ifdef CRTP_HAVE_LIBUSB
#include <libusb.h>

static void *usb_open(void *ctx, int index, char *err, size_t errlen) {
  (void)ctx;
  libusb_context *usb = NULL;
  int rc = libusb_init(&usb);
  if (rc != 0) {
    snprintf(err, errlen, "libusb: %s", libusb_strerror(rc));
    return NULL;
  }
  libusb_device **list = NULL;
  ssize_t n = libusb_get_device_list(usb, &list);
  libusb_device_handle *h = NULL;
  int seen = 0;
  for (ssize_t i = 0; i < n && !h; i++) {
    struct libusb_device_descriptor d;
    if (libusb_get_device_descriptor(list[i], &d) != 0 || d.idVendor != CRTP_RADIO_VENDOR ||
        d.idProduct != CRTP_RADIO_PRODUCT || seen++ != index)
      continue;
    if ((rc = libusb_open(list[i], &h)) != 0) {
      snprintf(err, errlen, "Crazyradio %d: cannot open it: %s (permissions: a udev rule?)", index,
               libusb_strerror(rc));
      h = NULL;
      break;
    }
  }
  if (n >= 0) libusb_free_device_list(list, 1);
  if (!h) {
    if (!err[0] || seen <= index)
      snprintf(err, errlen, "no Crazyradio %d (found %d with USB id %04x:%04x)", index, seen,
               CRTP_RADIO_VENDOR, CRTP_RADIO_PRODUCT);
    libusb_exit(usb);
    return NULL;
  }
  if ((rc = libusb_set_configuration(h, 1)) != 0 || (rc = libusb_claim_interface(h, 0)) != 0) {
    snprintf(err, errlen, "Crazyradio %d: cannot claim it: %s", index, libusb_strerror(rc));
    libusb_close(h);
    libusb_exit(usb);
    return NULL;
  }
  return h; /* the context lives as long as the process: one dongle per link */
}

static int usb_control(void *dev, uint8_t request, uint16_t value, const uint8_t *data,
                       uint16_t len) {
  int rc = libusb_control_transfer(dev, LIBUSB_REQUEST_TYPE_VENDOR | LIBUSB_ENDPOINT_OUT, request,
                                   value, 0, (unsigned char *)data, len, 1000);
  return rc == len ? 0 : -1;
}

static int usb_bulk(void *dev, uint8_t endpoint, uint8_t *data, int len, unsigned timeout_ms) {
  int moved = 0;
  int rc = libusb_bulk_transfer(dev, endpoint, data, len, &moved, timeout_ms);
  return rc == 0 || rc == LIBUSB_ERROR_TIMEOUT ? moved : -1;
}

static void usb_close(void *dev) {
  libusb_release_interface(dev, 0);
  libusb_close(dev);
}

const crtp_usb_ops *crtp_radio_libusb(void) {
  static const crtp_usb_ops ops = {usb_open, usb_control, usb_bulk, usb_close, NULL};
  return &ops;
}
#else
const crtp_usb_ops *crtp_radio_libusb(void) {
  return NULL;
}
#endif
