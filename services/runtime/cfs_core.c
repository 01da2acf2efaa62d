/* cfs_core: the executor core every driver steps with (see cfs_core.h). */
#include "cfs_core.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Every value written (out[o] NULL: not written) is finite and in range; types[o] is output o's
 * type. 0, or -1 naming the participant, task, tick, topic, vehicle and field. */
static int check_outputs(const cfs_participant *p, const cfs_task *t,
                         const cfs_type_info *const *types, void *const *out, int n_vehicles,
                         int64_t tick, char *err, size_t errlen) {
  int bad = 0;
  char first[256] = "";
  const char *topic = NULL;
  int vehicle = 0;
  for (int o = 0; o < t->n_out; o++) {
    const cfs_type_info *ti = types[o];
    if (!out[o] || !ti) continue;
    for (int v = 0; v < n_vehicles; v++) {
      char why[200];
      int n = cfs_sample_count_invalid(ti, (const char *)out[o] + (size_t)v * ti->size, why,
                                       sizeof why);
      if (n && !topic) {
        topic = t->out[o].topic;
        vehicle = v;
        snprintf(first, sizeof first, "%s", why);
      }
      bad += n;
    }
  }
  if (!bad) return 0;
  snprintf(err, errlen,
           "participant '%s' (task %s) produced %d invalid value%s at tick %lld: topic '%s' "
           "vehicle %d: %s",
           p->name, t->name, bad, bad > 1 ? "s" : "", (long long)tick, topic, vehicle, first);
  return -1;
}

int cfs_task_check_outputs(const cfs_participant *p, const cfs_task *t, void *const *out,
                           int n_vehicles, int64_t tick, char *err, size_t errlen) {
  const cfs_type_info *types[CFS_MAX_TASK_PORTS];
  for (int o = 0; o < t->n_out; o++)
    types[o] = cfs_type_find(t->out[o].type);
  return check_outputs(p, t, types, out, n_vehicles, tick, err, errlen);
}

/* Data order within a tick (Kahn's algorithm, stable by declaration order). */
static int order_tasks(cfs_core *c, char *err, size_t errlen) {
  int n = c->n_tasks;
  unsigned char *edge = calloc((size_t)n * (size_t)n + 1, 1);
  int *indeg = calloc((size_t)n + 1, sizeof *indeg), *done = calloc((size_t)n + 1, sizeof *done);
  int rc = 0;
  if (!edge || !indeg || !done) {
    snprintf(err, errlen, "out of memory");
    rc = -1;
  }
  for (int a = 0; rc == 0 && a < n; a++)
    for (int b = 0; b < n; b++) {
      const cfs_core_task *ta = &c->tasks[a], *tb = &c->tasks[b];
      if (a == b) continue;
      int dep = ta->p == tb->p && a < b; /* declared order inside a participant */
      for (int o = 0; o < ta->t->n_out && !dep; o++) {
        if (ta->t->out[o].offset_periods) continue;
        for (int i = 0; i < tb->t->n_in; i++)
          dep |= strcmp(tb->t->in[i].topic, ta->t->out[o].topic) == 0;
      }
      if (dep && !edge[a * n + b]) {
        edge[a * n + b] = 1;
        indeg[b]++;
      }
    }
  for (int k = 0; rc == 0 && k < n; k++) {
    int pick = -1;
    for (int i = 0; i < n && pick < 0; i++)
      if (!done[i] && indeg[i] == 0) pick = i;
    if (pick < 0) {
      snprintf(err, errlen,
               "tasks read each other's outputs within one tick (a cycle); one of "
               "them must write its output one period ahead");
      rc = -1;
      break;
    }
    done[pick] = 1;
    c->order[k] = pick;
    for (int j = 0; j < n; j++)
      if (edge[pick * n + j]) indeg[j]--;
  }
  free(done);
  free(indeg);
  free(edge);
  return rc;
}

static const cfs_type_info *port_type(const cfs_participant *p, const cfs_task *t,
                                      const cfs_port *port, char *err, size_t errlen) {
  const cfs_type_info *ti = cfs_type_find(port->type);
  if (!ti)
    snprintf(err, errlen, "participant '%s' (task %s): topic '%s' has unknown type '%s'", p->name,
             t->name, port->topic, port->type);
  return ti;
}

int cfs_core_init(cfs_core *c, cfs_participant *parts, int n_parts, int n_vehicles, char *err,
                  size_t errlen) {
  memset(c, 0, sizeof *c);
  c->n_vehicles = n_vehicles;
  c->publishing = -1;
  int n = 0;
  for (int i = 0; i < n_parts; i++)
    n += parts[i].n_tasks;
  c->tasks = calloc((size_t)n + 1, sizeof *c->tasks);
  c->order = calloc((size_t)n + 1, sizeof *c->order);
  if (!c->tasks || !c->order) {
    snprintf(err, errlen, "out of memory");
    return -1;
  }
  for (int i = 0; i < n_parts; i++)
    for (int k = 0; k < parts[i].n_tasks; k++) {
      cfs_core_task *ct = &c->tasks[c->n_tasks++];
      ct->p = &parts[i];
      ct->t = &parts[i].tasks[k];
      if (ct->t->rate_hz == 0) { /* a period needs a rate; which rates fit is the plan's call */
        snprintf(err, errlen,
                 "participant '%s' (task %s): a task rate of 0 Hz; it needs one of at "
                 "least 1 Hz",
                 ct->p->name, ct->t->name);
        return -1;
      }
      ct->dt_s = 1.0 / ct->t->rate_hz;
      for (int j = 0; j < ct->t->n_in; j++) {
        if (!(ct->in_type[j] = port_type(ct->p, ct->t, &ct->t->in[j], err, errlen))) return -1;
        if (!(ct->in_buf[j] = calloc((size_t)n_vehicles, ct->in_type[j]->size))) goto oom;
        ct->in[j] = ct->in_buf[j];
      }
      for (int o = 0; o < ct->t->n_out; o++) {
        if (!(ct->out_type[o] = port_type(ct->p, ct->t, &ct->t->out[o], err, errlen))) return -1;
        if (!(ct->out[o] = calloc((size_t)n_vehicles, ct->out_type[o]->size))) goto oom;
      }
    }
  return order_tasks(c, err, errlen);
oom:
  snprintf(err, errlen, "out of memory");
  return -1;
}

void cfs_core_free(cfs_core *c) {
  for (int k = 0; c->tasks && k < c->n_tasks; k++)
    for (int i = 0; i < CFS_MAX_TASK_PORTS; i++) {
      free(c->tasks[k].in_buf[i]);
      free(c->tasks[k].out[i]);
    }
  free(c->tasks);
  free(c->order);
  c->tasks = NULL;
  c->order = NULL;
  c->n_tasks = 0;
}

int cfs_core_task_index(const cfs_core *c, const cfs_participant *p, int k) {
  for (int i = 0; i < c->n_tasks; i++)
    if (c->tasks[i].p == p && c->tasks[i].t == &p->tasks[k]) return i;
  return -1;
}

void cfs_core_start(cfs_core *c, uint32_t base_rate_hz) {
  c->publishing = -1;
  for (int k = 0; k < c->n_tasks; k++) {
    cfs_core_task *ct = &c->tasks[k];
    ct->period = base_rate_hz / ct->t->rate_hz;
    ct->next = 0;
  }
}

int cfs_core_initial(cfs_core *c, const cfs_core_io *io, void *drv, char *err, size_t errlen) {
  for (int k = 0; k < c->n_tasks; k++) {
    cfs_core_task *ct = &c->tasks[k];
    const cfs_task *t = ct->t;
    if (!t->initial) continue;
    void *outs[CFS_MAX_TASK_PORTS] = {0};
    for (int o = 0; o < t->n_out; o++)
      if (t->out[o].offset_periods > 0) outs[o] = ct->out[o];
    cfs_step_ctx ctx = {0, 0, ct->dt_s, c->n_vehicles, t->task_ctx};
    if (t->initial(ct->p->self, &ctx, NULL, outs, err, errlen) != 0 ||
        check_outputs(ct->p, t, ct->out_type, outs, c->n_vehicles, 0, err, errlen) != 0)
      return -1;
    for (int o = 0; o < t->n_out; o++) {
      int rc = outs[o] ? io->write(drv, ct, o, 0, err, errlen) : 0;
      if (rc != 0) return rc;
    }
  }
  return 0;
}

int64_t cfs_core_next_tick(const cfs_core *c) {
  int64_t tick = INT64_MAX;
  for (int k = 0; k < c->n_tasks; k++)
    if (c->tasks[k].next < tick) tick = c->tasks[k].next;
  return tick;
}

/* Publishes task k's outputs from c->publish_out on; the step counts once all are out. */
static int publish(cfs_core *c, int k, int64_t tick, const cfs_core_io *io, void *drv, char *err,
                   size_t errlen) {
  cfs_core_task *ct = &c->tasks[k];
  for (int o = c->publish_out; o < ct->t->n_out; o++) {
    int rc = io->write(drv, ct, o, tick + ct->t->out[o].offset_periods * ct->period, err, errlen);
    if (rc != 0) {
      c->publishing = k;
      c->publish_out = o;
      c->publish_tick = tick;
      return rc;
    }
  }
  c->publishing = -1;
  c->publish_out = 0;
  ct->next += ct->period;
  c->steps++;
  return 0;
}

int cfs_core_finish_publish(cfs_core *c, const cfs_core_io *io, void *drv, char *err,
                            size_t errlen) {
  if (c->publishing < 0) return 0;
  return publish(c, c->publishing, c->publish_tick, io, drv, err, errlen);
}

int cfs_core_step(cfs_core *c, int64_t tick, int stop_task, const cfs_core_io *io, void *drv,
                  char *err, size_t errlen) {
  int rc = cfs_core_finish_publish(c, io, drv, err, errlen);
  if (rc != 0) return rc;
  for (int n = 0; n < c->n_tasks; n++) {
    int k = c->order[n];
    cfs_core_task *ct = &c->tasks[k];
    if (ct->next != tick) continue;
    if (k == stop_task) return CFS_CORE_STOPPED;
    const cfs_task *t = ct->t;
    for (int i = 0; i < t->n_in; i++)
      if ((rc = io->read(drv, ct, i, tick, err, errlen)) != 0) return rc;
    cfs_step_ctx ctx = {tick, tick / ct->period, ct->dt_s, c->n_vehicles, t->task_ctx};
    if (t->step(ct->p->self, &ctx, ct->in, ct->out, err, errlen) != 0 ||
        check_outputs(ct->p, t, ct->out_type, ct->out, c->n_vehicles, tick, err, errlen) != 0)
      return -1;
    c->publish_out = 0;
    if ((rc = publish(c, k, tick, io, drv, err, errlen)) != 0) return rc;
  }
  return 0;
}
