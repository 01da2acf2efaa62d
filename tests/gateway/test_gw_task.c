/* gw_task and gw_udp: samples <-> wire values in IDL field order, the controller's hello (tasks
 * and parameters) and a device's checks of it, parameters adopted exactly, device addresses,
 * and the loopback datagram link with its deadlines. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <arpa/inet.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

#include "cfs_time.h"
#include "gw_task.h"
#include "gw_udp.h"

/* State has 16 values: pos_m[3], quat_xyzw[4], rpy_deg[3], vel_ms[3], omega_rads[3]. */
static void test_state_values_in_idl_order(void **state) {
  (void)state;
  const cfs_type_info *t = cfs_type_find("State");
  assert_non_null(t);
  assert_int_equal(gw_sample_values(t), 16);
  assert_int_equal(gw_sample_values(cfs_type_find("Setpoint")), 7);
  assert_int_equal(gw_sample_values(cfs_type_find("Motors")), 4);
  cfsim_State s[2];
  memset(s, 0, sizeof s);
  for (int v = 0; v < 2; v++) {
    s[v].vehicle = (uint32_t)v;
    s[v].tick = 77;
    for (int i = 0; i < 3; i++) {
      s[v].pos_m[i] = 100 * v + i;
      s[v].rpy_deg[i] = 100 * v + 20 + i;
      s[v].vel_ms[i] = 100 * v + 30 + i;
      s[v].omega_rads[i] = 100 * v + 40 + i;
    }
    for (int i = 0; i < 4; i++)
      s[v].quat_xyzw[i] = 100 * v + 10 + i;
  }
  double values[32];
  gw_samples_pack(t, s, 2, values);
  const double want0[16] = {0, 1, 2, 10, 11, 12, 13, 20, 21, 22, 30, 31, 32, 40, 41, 42};
  assert_memory_equal(values, want0, sizeof want0);
  assert_true(values[16] == 100 && values[19] == 110 && values[31] == 142);
  cfsim_State back[2];
  memset(back, 0, sizeof back);
  gw_samples_unpack(t, values, 2, back);
  assert_int_equal(back[1].vehicle, 0); /* stamps are the executor's business */
  assert_int_equal(back[1].tick, 0);
  back[0].vehicle = 0, back[1].vehicle = 1, back[0].tick = back[1].tick = 77;
  assert_memory_equal(back, s, sizeof s);
}

typedef struct {
  cfs_scenario sc;
  cfs_run_params run;
  cfs_participant p;
  gw_wire_msg *hello, *other;
} fixture;

static int setup(void **state) {
  fixture *f = calloc(1, sizeof *f);
  char err[512];
  f->hello = calloc(1, sizeof *f->hello);
  f->other = calloc(1, sizeof *f->other);
  if (!f->hello || !f->other) return -1;
  if (cfs_scenario_load(&f->sc, "paper/lemniscate", err, sizeof err) != 0 ||
      cfs_scenario_set(&f->sc, "run.gateway_for=controller", err, sizeof err) != 0 ||
      cfs_scenario_set(&f->sc, "run.realtime=1", err, sizeof err) != 0 ||
      cfs_run_params_load(&f->sc, &f->run, err, sizeof err) != 0 ||
      controller_service.create(&f->p, &f->sc, &f->run, err, sizeof err) != 0) {
    fprintf(stderr, "setup: %s\n", err);
    return -1;
  }
  gw_task_describe(&f->p, f->hello);
  if (gw_service_params(&controller_service, &f->sc, f->hello, err, sizeof err) != 0) {
    fprintf(stderr, "setup: %s\n", err);
    return -1;
  }
  *state = f;
  return 0;
}

static int teardown(void **state) {
  fixture *f = *state;
  cfs_participant_destroy(&f->p);
  cfs_scenario_free(&f->sc);
  free(f->hello);
  free(f->other);
  free(f);
  return 0;
}

static const char *param(const gw_wire_msg *m, const char *key) {
  for (int i = 0; i < m->n_params; i++)
    if (strcmp(m->params[i].key, key) == 0) return m->params[i].value;
  return NULL;
}

/* The controller: attitude at 100 Hz (set point, gyro, attitude in; nothing out) and the mixer
 * at 240 Hz (set point in, motors out). */
static void test_controller_tasks(void **state) {
  fixture *f = *state;
  const gw_wire_msg *h = f->hello;
  assert_int_equal(h->n_tasks, 2);
  assert_string_equal(h->tasks[0].name, "attitude");
  assert_int_equal(h->tasks[0].rate_hz, 100);
  assert_int_equal(h->tasks[0].n_in, 3);
  assert_string_equal(h->tasks[0].in[0], "Setpoint");
  assert_string_equal(h->tasks[0].in[1], "Imu");
  assert_string_equal(h->tasks[0].in[2], "Attitude"); /* attitude_source: estimator */
  assert_int_equal(h->tasks[0].n_out, 0);
  assert_string_equal(h->tasks[1].name, "mixer");
  assert_int_equal(h->tasks[1].rate_hz, 240);
  assert_string_equal(h->tasks[1].out[0], "Motors");
  gw_task_shape shape[CFS_MAX_TASKS];
  char why[256];
  assert_int_equal(gw_task_shapes(&f->p, shape, why, sizeof why), 0);
  assert_int_equal(shape[0].in_values[0], 7);
  assert_int_equal(shape[0].in_values[1], 6);
  assert_int_equal(shape[0].in_values[2], 3);
  assert_int_equal(shape[1].out_values[0], 4);
  assert_int_equal(shape[1].out_initial[0], 0);
  assert_int_equal(gw_task_compare(&f->p, h, why, sizeof why), 0);
  *f->other = *h;
  f->other->tasks[1].rate_hz = 500;
  assert_int_equal(gw_task_compare(&f->p, f->other, why, sizeof why), -1);
  assert_string_equal(why, "task 1: the run has 'mixer' at 500 Hz with 1 inputs and 1 outputs, "
                           "this device 'mixer' at 240 Hz with 1 and 1 (or the port types differ)");
  *f->other = *h;
  snprintf(f->other->tasks[0].in[2], GW_WIRE_NAME_LEN, "State");
  assert_int_equal(gw_task_compare(&f->p, f->other, why, sizeof why), -1);
}

/* What the gateway registers for physics, built with tasks_only (no Bullet world: the model
 * runs on the device), has the tasks a full create has, in both profiles. */
static void test_physics_tasks_only(void **state) {
  (void)state;
  const char *const profiles[] = {"profile=paper2022", "profile=cf2firmware"};
  for (int k = 0; k < 2; k++) {
    cfs_scenario sc;
    cfs_run_params run;
    char err[512], why[256];
    assert_int_equal(cfs_scenario_load(&sc, "paper/lemniscate", err, sizeof err), 0);
    assert_int_equal(cfs_scenario_set(&sc, profiles[k], err, sizeof err), 0);
    assert_int_equal(cfs_run_params_load(&sc, &run, err, sizeof err), 0);
    cfs_participant full, declared;
    memset(&full, 0, sizeof full);
    memset(&declared, 0, sizeof declared);
    declared.tasks_only = 1;
    assert_int_equal(physics_service.create(&full, &sc, &run, err, sizeof err), 0);
    assert_int_equal(physics_service.create(&declared, &sc, &run, err, sizeof err), 0);
    gw_wire_msg *hello = calloc(1, sizeof *hello);
    assert_non_null(hello);
    gw_task_describe(&full, hello);
    assert_int_equal(hello->n_tasks, 1);
    assert_int_equal(gw_task_compare(&declared, hello, why, sizeof why), 0);
    assert_int_equal(declared.tasks[0].out[0].offset_periods, 1);
    assert_non_null(declared.tasks[0].initial);
    free(hello);
    cfs_participant_destroy(&declared);
    cfs_participant_destroy(&full);
    cfs_scenario_free(&sc);
  }
}

/* The hello carries what the controller reads, resolved; execution-only run keys stay out. */
static void test_hello_parameters(void **state) {
  fixture *f = *state;
  const gw_wire_msg *h = f->hello;
  assert_string_equal(param(h, "controller.attitude_source"), "estimator");
  assert_string_equal(param(h, "run.rows"), "3001"); /* trajectory.rows resolved */
  assert_string_equal(param(h, "run.start_z"), "2");
  assert_string_equal(param(h, "object"), "whitebox");
  assert_null(param(h, "run.realtime"));
  assert_null(param(h, "run.gateway_for"));
  assert_null(param(h, "run.lease_s"));
  assert_null(param(h, "physics.mass")); /* another service's */
  assert_true(h->n_params > 10 && h->n_params <= GW_WIRE_MAX_PARAMS);
}

/* A device with its own settings compares: the first difference is named. */
static void test_parameter_check(void **state) {
  fixture *f = *state;
  char why[256];
  assert_int_equal(gw_params_compare(f->hello, f->hello, why, sizeof why), 0);
  *f->other = *f->hello;
  for (int i = 0; i < f->other->n_params; i++)
    if (strcmp(f->other->params[i].key, "controller.attitude_source") == 0)
      snprintf(f->other->params[i].value, GW_WIRE_VALUE_LEN, "truth");
  assert_int_equal(gw_params_compare(f->hello, f->other, why, sizeof why), -1);
  assert_string_equal(why, "parameter controller.attitude_source: the run has truth, this device "
                           "estimator");
  *f->other = *f->hello;
  f->other->n_params--; /* the run no longer sends its last parameter */
  assert_int_equal(gw_params_compare(f->hello, f->other, why, sizeof why), -1);
  char want[200];
  snprintf(want, sizeof want, "parameter %s: the run does not send it",
           f->hello->params[f->hello->n_params - 1].key);
  assert_string_equal(why, want);
}

/* A device that adopts the hello's parameters resolves exactly the same ones (doubles at 17
 * digits, names of choices), so its model is the run's. */
static void test_parameters_adopted_exactly(void **state) {
  fixture *f = *state;
  char err[512], why[256];
  gw_wire_msg *h = f->hello;
  for (int i = 0; i < h->n_params; i++)
    if (strcmp(h->params[i].key, "controller.attitude_source") == 0)
      snprintf(h->params[i].value, GW_WIRE_VALUE_LEN, "truth");
  h->params[h->n_params++] = (gw_wire_param){"extra.text", "\"q\\uote\" and ''"};
  cfs_scenario sc;
  /* quotes and backslashes survive the trip through YAML */
  assert_int_equal(gw_params_scenario(h, &sc, err, sizeof err), 0);
  assert_string_equal(cfs_scenario_get(&sc, "extra.text"), "\"q\\uote\" and ''");
  cfs_scenario_free(&sc);
  h->n_params--;
  assert_int_equal(gw_params_scenario(h, &sc, err, sizeof err), 0);
  assert_int_equal(gw_service_params(&controller_service, &sc, f->other, err, sizeof err), 0);
  assert_int_equal(gw_params_compare(f->other, h, why, sizeof why), 0);
  assert_string_equal(param(f->other, "controller.attitude_source"), "truth");
  cfs_run_params run;
  cfs_participant p;
  memset(&p, 0, sizeof p);
  assert_int_equal(cfs_run_params_load(&sc, &run, err, sizeof err), 0);
  assert_int_equal(run.rows, 3001);
  assert_int_equal(controller_service.create(&p, &sc, &run, err, sizeof err), 0);
  assert_string_equal(p.tasks[0].in[2].type, "State"); /* truth feedback: the adopted value */
  cfs_participant_destroy(&p);
  cfs_scenario_free(&sc);
}

static void test_addresses(void **state) {
  (void)state;
  gw_udp_addr a;
  char err[256];
  assert_int_equal(gw_udp_parse("udp://127.0.0.1:9310", &a, err, sizeof err), 0);
  assert_string_equal(a.text, "udp://127.0.0.1:9310");
  assert_int_equal(ntohs(a.sa.sin_port), 9310);
  assert_int_equal(ntohl(a.sa.sin_addr.s_addr), 0x7f000001u);
  assert_int_equal(gw_udp_parse("127.0.0.1:1", &a, err, sizeof err), 0);
  assert_string_equal(a.text, "udp://127.0.0.1:1");
  static const struct {
    const char *spec, *reason;
  } bad[] = {
      {"udp://localhost:9310", "'localhost' is not a numeric IPv4 address"},
      {"udp://127.0.0.1:0", "port must be 1..65535"},
      {"udp://127.0.0.1:65536", "port must be 1..65535"},
      {"udp://127.0.0.1:93x", "port must be 1..65535"},
      {"udp://127.0.0.1:", "port must be 1..65535"},
      {"udp://127.0.0.1", "expected udp://A.B.C.D:PORT"},
      {"udp://:9310", "expected udp://A.B.C.D:PORT"},
  };
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    err[0] = '\0';
    assert_int_equal(gw_udp_parse(bad[i].spec, &a, err, sizeof err), -1);
    if (!strstr(err, bad[i].reason)) fail_msg("%s: '%s'", bad[i].spec, err);
  }
}

/* A bound socket on an ephemeral loopback port (port 0 is not an address users may give). */
static int bind_ephemeral(gw_udp_addr *a) {
  memset(a, 0, sizeof *a);
  a->sa.sin_family = AF_INET;
  a->sa.sin_addr.s_addr = htonl(0x7f000001u);
  char err[256];
  int fd = gw_udp_bind(a, err, sizeof err);
  assert_true(fd >= 0);
  socklen_t len = sizeof a->sa;
  assert_int_equal(getsockname(fd, (struct sockaddr *)&a->sa, &len), 0);
  gw_udp_format(&a->sa, a->text, sizeof a->text);
  return fd;
}

static void test_loopback_link(void **state) {
  (void)state;
  gw_udp_addr dev;
  char err[256];
  int dfd = bind_ephemeral(&dev);
  int gfd = gw_udp_connect(&dev, err, sizeof err);
  assert_true(gfd >= 0);
  uint8_t buf[64];
  /* nothing there: the wait ends at its deadline, not before */
  double t0 = cfs_now_s();
  assert_int_equal(gw_udp_recv(dfd, buf, sizeof buf, 0.05, NULL), 0);
  assert_true(cfs_now_s() - t0 >= 0.045);
  static const uint8_t hi[] = "hello";
  assert_int_equal(gw_udp_send(gfd, hi, 5, NULL), 0);
  struct sockaddr_in from;
  assert_int_equal(gw_udp_recv(dfd, buf, sizeof buf, 1.0, &from), 5);
  assert_memory_equal(buf, "hello", 5);
  /* the answer goes back to where it came from */
  assert_int_equal(gw_udp_send(dfd, (const uint8_t *)"ok", 2, &from), 0);
  assert_int_equal(gw_udp_recv(gfd, buf, sizeof buf, 1.0, NULL), 2);
  /* a datagram larger than the buffer is reported, not cut */
  uint8_t big[100];
  memset(big, 'x', sizeof big);
  assert_int_equal(gw_udp_send(gfd, big, sizeof big, NULL), 0);
  assert_int_equal(gw_udp_recv(dfd, buf, sizeof buf, 1.0, NULL), GW_UDP_UNREADABLE);
  /* the device is gone: its closed port shows up as ECONNREFUSED on the connected socket */
  close(dfd);
  assert_int_equal(gw_udp_send(gfd, hi, 5, NULL), 0);
  long n = gw_udp_recv(gfd, buf, sizeof buf, 1.0, NULL);
  assert_int_equal(n, -1);
  assert_int_equal(errno, ECONNREFUSED);
  close(gfd);
}

/* run.gateway_for: the participant keeps its name and role, only its program changes. */
static int lineup_with(const char *const *sets, cfs_lineup *l, char *err, size_t errlen) {
  cfs_scenario sc;
  cfs_run_params run;
  int rc = cfs_scenario_load(&sc, "paper/lemniscate", err, errlen);
  for (int i = 0; rc == 0 && sets[i]; i++)
    rc = cfs_scenario_set(&sc, sets[i], err, errlen);
  if (rc == 0) rc = cfs_run_params_load(&sc, &run, err, errlen);
  if (rc == 0) rc = cfs_lineup_build(&sc, &run, l, err, errlen);
  cfs_scenario_free(&sc);
  return rc;
}

static void test_lineup(void **state) {
  (void)state;
  cfs_lineup l;
  char err[512] = "";
  const char *const controller[] = {"run.gateway_for=controller",
                                    "run.gateway_device=udp://127.0.0.1:9310", NULL};
  assert_int_equal(lineup_with(controller, &l, err, sizeof err), 0);
  assert_int_equal(l.n, 6); /* physics controller sensors estimator trajectory recorder */
  for (int i = 0; i < l.n; i++) {
    char service[96];
    snprintf(service, sizeof service, "cfsim-%s", l.e[i].role);
    assert_string_equal(l.e[i].name, l.e[i].role);
    if (strcmp(l.e[i].role, "controller") == 0)
      assert_string_equal(l.e[i].program,
                          "cfsim-gateway --role controller --device udp://127.0.0.1:9310");
    else
      assert_string_equal(l.e[i].program, service);
  }
  const char *const trajectory[] = {"run.gateway_for=trajectory",
                                    "run.gateway_device=udp://127.0.0.1:1", NULL};
  assert_int_equal(lineup_with(trajectory, &l, err, sizeof err), 0); /* a client of the scenario */
  assert_string_equal(l.e[4].name, "trajectory");
  assert_string_equal(l.e[4].program, "cfsim-gateway --role trajectory --device udp://127.0.0.1:1");
  static const struct {
    const char *sets[3], *reason;
  } bad[] = {
      {{"run.gateway_for=recorder", "run.gateway_device=udp://127.0.0.1:9310"},
       "run.gateway_for = 'recorder': no service of that role in this run"},
      {{"run.gateway_for=odemodel", "run.gateway_device=udp://127.0.0.1:9310"},
       "run.gateway_for = 'odemodel': no service of that role in this run"}, /* white-box run */
      {{"run.gateway_for=controller"}, "needs run.gateway_device = udp://A.B.C.D:PORT"},
      {{"run.gateway_for=controller", "run.gateway_device=udp://127.0.0.1:9310 --x"},
       "(no spaces)"},
      {{"run.gateway_for=controller",
        "run.gateway_device=udp://127.0.0.1:9310/a-very-long-tail-that-is-no-address-at-all"},
       "too long for the gateway's command line"},
  };
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    const char *sets[3] = {bad[i].sets[0], bad[i].sets[1], NULL};
    err[0] = '\0';
    assert_int_equal(lineup_with(sets, &l, err, sizeof err), -1);
    if (!strstr(err, bad[i].reason)) fail_msg("case %zu: '%s'", i, err);
  }
  /* the gateway does not change results: its keys stay out of the log, like the lease */
  assert_int_equal(cfs_run_param_affects_results("run.gateway_for"), 0);
  assert_int_equal(cfs_run_param_affects_results("run.gateway_device"), 0);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_state_values_in_idl_order),
      cmocka_unit_test(test_physics_tasks_only),
      cmocka_unit_test_setup_teardown(test_controller_tasks, setup, teardown),
      cmocka_unit_test_setup_teardown(test_hello_parameters, setup, teardown),
      cmocka_unit_test_setup_teardown(test_parameter_check, setup, teardown),
      cmocka_unit_test_setup_teardown(test_parameters_adopted_exactly, setup, teardown),
      cmocka_unit_test(test_addresses),
      cmocka_unit_test(test_loopback_link),
      cmocka_unit_test(test_lineup),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
