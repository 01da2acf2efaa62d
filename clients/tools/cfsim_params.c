/* cfsim-params: `./cfsim params [PREFIX]`, every parameter of every table: key, default, unit,
 * valid range and meaning, from the same tables the programs read (cfs_registry). --markdown
 * writes docs/parameters.md (a test keeps that file in sync with the tables). */
#include <stdio.h>
#include <string.h>

#include "cfs_registry.h"
#include "cfs_run.h"
#include "cfs_version.h"

static void usage(FILE *out) {
  fprintf(out,
          "usage: %s [PREFIX] [--markdown]\n"
          "  Lists every parameter (or those whose key starts with PREFIX, e.g. physics):\n"
          "  key, default, unit, valid range and meaning. Scenarios and --set key=value set\n"
          "  them; a value outside its range is refused before a run starts.\n"
          "  --markdown  the list as docs/parameters.md\n",
          cfs_version_command("cfsim-params"));
}

static void default_text(const cfs_param_def *d, char *out, size_t outlen) {
  switch (d->type) {
  case CFS_PARAM_DOUBLE:
  case CFS_PARAM_INT:
    snprintf(out, outlen, "%.10g", d->def);
    break;
  case CFS_PARAM_ENUM:
    snprintf(out, outlen, "%s", d->choices[(int)d->def]);
    break;
  case CFS_PARAM_STRING:
    snprintf(out, outlen, "%s", d->def_str && d->def_str[0] ? d->def_str : "\"\"");
    break;
  }
}

/* A markdown table cell: '|' would end it. */
static void md_cell(const char *s) {
  for (; *s; s++) {
    if (*s == '|') fputc('\\', stdout);
    fputc(*s, stdout);
  }
}

static void markdown(const cfs_param_table *const *t, size_t n) {
  printf("# Parameters\n\n"
         "Every parameter a scenario or `--set key=value` can set, generated from the parameter\n"
         "tables the programs read (`./cfsim params --markdown > docs/parameters.md`; the test\n"
         "`docs.parameters` fails when this file and the tables differ). `./cfsim params PREFIX`\n"
         "lists the same in a terminal. A value outside its valid range (`[a, b]` inclusive,\n"
         "`(a, b]` excluding a) or not finite is refused, naming the key, before a run starts.\n");
  for (size_t i = 0; i < n; i++) {
    printf("\n## %s\n\n| key | default | unit | valid | meaning |\n|---|---|---|---|---|\n",
           t[i]->section[0] ? t[i]->section : "(top level)");
    for (size_t k = 0; k < t[i]->n_defs; k++) {
      const cfs_param_def *d = &t[i]->defs[k];
      char def[96], unit[64], range[256];
      default_text(d, def, sizeof def);
      cfs_params_unit(d, unit, sizeof unit);
      cfs_params_format_range(d, range, sizeof range);
      printf("| `%s` | ", d->key);
      md_cell(def);
      printf(" | ");
      md_cell(unit);
      printf(" | ");
      md_cell(range);
      printf(" | ");
      md_cell(d->help);
      printf(" |\n");
    }
  }
}

int main(int argc, char **argv) {
  int standard = cfs_version_standard_options(argc, argv, "cfsim-params", usage);
  if (standard >= 0) return standard;
  const char *prefix = "";
  int md = 0;
  for (int i = 1; i < argc; i++) {
    if (strcmp(argv[i], "--markdown") == 0) {
      md = 1;
    } else if (argv[i][0] != '-' && !prefix[0]) {
      prefix = argv[i];
    } else {
      usage(stderr);
      return CFS_EXIT_USAGE;
    }
  }
  size_t n;
  const cfs_param_table *const *t = cfs_registry_tables(&n);
  if (md) {
    markdown(t, n);
    return fflush(stdout) == 0 ? CFS_EXIT_OK : CFS_EXIT_ERROR;
  }
  int shown = 0;
  for (size_t i = 0; i < n; i++)
    for (size_t k = 0; k < t[i]->n_defs; k++) {
      const cfs_param_def *d = &t[i]->defs[k];
      if (strncmp(d->key, prefix, strlen(prefix)) != 0) continue;
      char def[96], unit[64], range[256];
      default_text(d, def, sizeof def);
      cfs_params_unit(d, unit, sizeof unit);
      cfs_params_format_range(d, range, sizeof range);
      if (!shown++)
        printf("%-36s %-14s %-14s %-22s %s\n", "KEY", "DEFAULT", "UNIT", "VALID", "MEANING");
      printf("%-36s %-14s %-14s %-22s %s\n", d->key, def, unit[0] ? unit : "-", range, d->help);
    }
  if (!shown) {
    fprintf(stderr, "cfsim-params: no parameter starts with '%s'; sections:", prefix);
    for (size_t i = 0; i < n; i++)
      fprintf(stderr, "%s %s", i ? "," : "", t[i]->section[0] ? t[i]->section : "object, profile");
    fprintf(stderr, "\n");
    return CFS_EXIT_USAGE;
  }
  return fflush(stdout) == 0 ? CFS_EXIT_OK : CFS_EXIT_ERROR;
}
