/* chain_ref: the synthetic chain computed in one process, printed like cfsim-logdump, so the
 * distributed run can be compared with it line by line. The rule is applied by hand: at tick t
 * each link reads its input's latest stamp <= t; links due at the same tick run in data order
 * (b, c, d, then a, whose output is stamped one period ahead). */
#include <stdio.h>
#include <stdlib.h>

#include "chain_model.h"

enum { A, B, C, D, NT };
static const char *const topic[NT] = {"chain_a", "chain_b", "chain_c", "chain_d"};
static const int period[NT] = {5, 12, 25, 24}; /* base 1200 Hz: 240, 100, 48, 50 Hz */

int main(int argc, char **argv) {
  if (argc != 4) {
    fprintf(stderr, "usage: chain_ref END_TICK GAIN BIAS\n");
    return 2;
  }
  long end = atol(argv[1]);
  double gain = atof(argv[2]), bias = atof(argv[3]);
  /* value[0] and value[1] per topic and stamp */
  double(*v)[NT][2] = calloc((size_t)end + 6, sizeof *v);
  if (!v) return 1;
  double a_state = 0;
  for (long t = 0; t <= end; t++) {
    if (t % period[B] == 0) {
      v[t][B][0] = chain_b(v[t - t % period[A]][A][0], t / period[B]);
      v[t][B][1] = (double)(t / period[B]);
    }
    if (t % period[C] == 0)
      v[t][C][0] = chain_c(v[t - t % period[B]][B][0], v[t - t % period[A]][A][0]);
    if (t % period[D] == 0) v[t][D][0] = chain_d(v[t - t % period[C]][C][0]);
    if (t % period[A] == 0) {
      a_state = chain_a_next(a_state, v[t - t % period[D]][D][0], gain, bias);
      v[t + period[A]][A][0] = a_state;
    }
  }
  for (long t = 0; t <= end; t++)
    for (int k = 0; k < NT; k++)
      if (t % period[k] == 0)
        printf("%s 0 %ld %s value=%.17g,%.17g,0,0\n", topic[k], t, topic[k], v[t][k][0],
               v[t][k][1]);
  free(v);
  return 0;
}
