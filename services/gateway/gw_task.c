#include "gw_task.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int gw_sample_values(const cfs_type_info *t) {
  int n = 0;
  for (int f = 0; f < t->n_fields; f++)
    n += t->fields[f].count;
  return n;
}

void gw_samples_pack(const cfs_type_info *t, const void *samples, int n_vehicles, double *values) {
  for (int v = 0; v < n_vehicles; v++) {
    const char *s = (const char *)samples + (size_t)v * t->size;
    for (int f = 0; f < t->n_fields; f++) {
      memcpy(values, s + t->fields[f].offset, (size_t)t->fields[f].count * sizeof(double));
      values += t->fields[f].count;
    }
  }
}

void gw_samples_unpack(const cfs_type_info *t, const double *values, int n_vehicles,
                       void *samples) {
  for (int v = 0; v < n_vehicles; v++) {
    char *s = (char *)samples + (size_t)v * t->size;
    for (int f = 0; f < t->n_fields; f++) {
      memcpy(s + t->fields[f].offset, values, (size_t)t->fields[f].count * sizeof(double));
      values += t->fields[f].count;
    }
  }
}

static const cfs_type_info *port_type(const cfs_task *t, const cfs_port *port, char *err,
                                      size_t errlen) {
  const cfs_type_info *ti = cfs_type_find(port->type);
  if (!ti)
    snprintf(err, errlen, "task '%s': unknown type '%s'", t->name, port->type);
  else if (gw_sample_values(ti) > GW_WIRE_MAX_VALUES) {
    snprintf(err, errlen, "task '%s': type '%s' has more than %d values", t->name, port->type,
             GW_WIRE_MAX_VALUES);
    ti = NULL;
  }
  return ti;
}

int gw_task_shapes(const cfs_participant *p, gw_task_shape *shapes, char *err, size_t errlen) {
  if (p->n_tasks > GW_WIRE_MAX_TASKS) {
    snprintf(err, errlen, "%d tasks: the wire carries at most %d", p->n_tasks, GW_WIRE_MAX_TASKS);
    return -1;
  }
  for (int k = 0; k < p->n_tasks; k++) {
    const cfs_task *t = &p->tasks[k];
    gw_task_shape *s = &shapes[k];
    memset(s, 0, sizeof *s);
    s->n_in = t->n_in;
    s->n_out = t->n_out;
    for (int i = 0; i < t->n_in; i++) {
      if (!(s->in_type[i] = port_type(t, &t->in[i], err, errlen))) return -1;
      s->in_values[i] = gw_sample_values(s->in_type[i]);
    }
    for (int o = 0; o < t->n_out; o++) {
      if (!(s->out_type[o] = port_type(t, &t->out[o], err, errlen))) return -1;
      s->out_values[o] = gw_sample_values(s->out_type[o]);
      s->out_initial[o] = t->out[o].offset_periods > 0;
    }
  }
  return 0;
}

void gw_task_describe(const cfs_participant *p, gw_wire_msg *hello) {
  hello->n_tasks = p->n_tasks;
  for (int k = 0; k < p->n_tasks; k++) {
    const cfs_task *t = &p->tasks[k];
    gw_wire_task *w = &hello->tasks[k];
    snprintf(w->name, sizeof w->name, "%s", t->name);
    w->rate_hz = t->rate_hz;
    w->n_in = t->n_in;
    w->n_out = t->n_out;
    for (int i = 0; i < t->n_in; i++)
      snprintf(w->in[i], sizeof w->in[i], "%s", t->in[i].type);
    for (int o = 0; o < t->n_out; o++)
      snprintf(w->out[o], sizeof w->out[o], "%s", t->out[o].type);
  }
}

int gw_task_compare(const cfs_participant *p, const gw_wire_msg *hello, char *why, size_t whylen) {
  if (hello->n_tasks != p->n_tasks) {
    snprintf(why, whylen, "the run's %s has %d tasks, this device's %d", p->role, hello->n_tasks,
             p->n_tasks);
    return -1;
  }
  for (int k = 0; k < p->n_tasks; k++) {
    const cfs_task *t = &p->tasks[k];
    const gw_wire_task *w = &hello->tasks[k];
    int same = strcmp(w->name, t->name) == 0 && w->rate_hz == t->rate_hz && w->n_in == t->n_in &&
               w->n_out == t->n_out;
    for (int i = 0; same && i < t->n_in; i++)
      same = strcmp(w->in[i], t->in[i].type) == 0;
    for (int o = 0; same && o < t->n_out; o++)
      same = strcmp(w->out[o], t->out[o].type) == 0;
    if (!same) {
      snprintf(why, whylen,
               "task %d: the run has '%s' at %u Hz with %d inputs and %d outputs, this device "
               "'%s' at %u Hz with %d and %d (or the port types differ)",
               k, w->name, w->rate_hz, w->n_in, w->n_out, t->name, t->rate_hz, t->n_in, t->n_out);
      return -1;
    }
  }
  return 0;
}

/* Appends every parameter of t whose values are already resolved in `values`. */
static int add_params(const cfs_param_table *t, const void *values, int run_table,
                      gw_wire_msg *hello, char *err, size_t errlen) {
  for (size_t i = 0; i < t->n_defs; i++) {
    const cfs_param_def *d = &t->defs[i];
    if (run_table && !cfs_run_param_affects_results(d->key)) continue;
    if (hello->n_params == GW_WIRE_MAX_PARAMS) {
      snprintf(err, errlen, "more than %d parameters for one hello", GW_WIRE_MAX_PARAMS);
      return -1;
    }
    gw_wire_param *p = &hello->params[hello->n_params++];
    snprintf(p->key, sizeof p->key, "%s", d->key);
    cfs_params_format(d, values, p->value, sizeof p->value);
  }
  return 0;
}

int gw_service_params(const cfs_service *svc, const cfs_scenario *sc, gw_wire_msg *hello, char *err,
                      size_t errlen) {
  hello->n_params = 0;
  /* run parameters as every service sees them (trajectory.rows resolved into run.rows) */
  cfs_run_params run;
  if (cfs_run_params_load(sc, &run, err, errlen) != 0 ||
      add_params(&cfs_run_param_table, &run, 1, hello, err, errlen) != 0)
    return -1;
  for (size_t k = 0; k < svc->n_tables; k++) {
    const cfs_param_table *t = svc->tables[k];
    void *values = calloc(1, t->struct_size);
    if (!values) return cfs_service_oom(err, errlen);
    int rc = cfs_scenario_apply(sc, t, values, err, errlen);
    if (rc == 0) rc = add_params(t, values, 0, hello, err, errlen);
    free(values);
    if (rc != 0) return -1;
  }
  return 0;
}

static const gw_wire_param *find_param(const gw_wire_msg *m, const char *key) {
  for (int i = 0; i < m->n_params; i++)
    if (strcmp(m->params[i].key, key) == 0) return &m->params[i];
  return NULL;
}

int gw_params_compare(const gw_wire_msg *mine, const gw_wire_msg *theirs, char *why,
                      size_t whylen) {
  for (int i = 0; i < theirs->n_params; i++) {
    const gw_wire_param *t = &theirs->params[i], *m = find_param(mine, t->key);
    if (!m) {
      snprintf(why, whylen, "parameter %s = %s: this device has no such parameter", t->key,
               t->value);
      return -1;
    }
    if (strcmp(m->value, t->value) != 0) {
      snprintf(why, whylen, "parameter %s: the run has %s, this device %s", t->key, t->value,
               m->value);
      return -1;
    }
  }
  for (int i = 0; i < mine->n_params; i++)
    if (!find_param(theirs, mine->params[i].key)) {
      snprintf(why, whylen, "parameter %s: the run does not send it", mine->params[i].key);
      return -1;
    }
  return 0;
}

/* The hello's parameters as YAML text (flat keys, double-quoted values), parsed like a
 * scenario file: empty values and every other text survive exactly. */
int gw_params_scenario(const gw_wire_msg *hello, cfs_scenario *sc, char *err, size_t errlen) {
  size_t cap = 64 + (size_t)hello->n_params * (GW_WIRE_KEY_LEN + 2 * GW_WIRE_VALUE_LEN + 8);
  char *yaml = malloc(cap);
  if (!yaml) return cfs_service_oom(err, errlen);
  size_t n = (size_t)snprintf(yaml, cap, "name: \"device\"\n");
  for (int i = 0; i < hello->n_params; i++) {
    const gw_wire_param *p = &hello->params[i];
    n += (size_t)snprintf(yaml + n, cap - n, "%s: \"", p->key);
    for (const char *c = p->value; *c; c++) {
      if ((unsigned char)*c < 0x20) {
        free(yaml);
        snprintf(err, errlen, "parameter %s: control character in its value", p->key);
        return -1;
      }
      if (*c == '"' || *c == '\\') yaml[n++] = '\\';
      yaml[n++] = *c;
    }
    n += (size_t)snprintf(yaml + n, cap - n, "\"\n");
  }
  memset(sc, 0, sizeof *sc);
  int rc = cfs_scenario_parse(sc, yaml, n, "the gateway's hello", err, errlen);
  free(yaml);
  return rc;
}
