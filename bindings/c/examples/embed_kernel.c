/* Embedding the tasc kernel in a C program: the kernel of a compiled task drives the
 * simulated cell (the sim backend's robot and the task's simulated sensors) in a plain
 * loop at a fixed rate, as a controller process or a PLC task would drive real hardware.
 *
 *   tasc-c-example [TASK [SECONDS [RATE_HZ]]]      (default: rosta 20 1000)
 *
 * Exit status 0 when every output ends within its tolerance of the taught reference. */
#include <tasc/tasc.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#define CHECK(call)                                                                              \
  do {                                                                                           \
    tasc_status s_ = (call);                                                                     \
    if (s_ != TASC_OK) {                                                                         \
      fprintf(stderr, "%s failed: %s (%s)\n", #call, tasc_status_string(s_), tasc_last_error()); \
      goto done;                                                                                 \
    }                                                                                            \
  } while (0)

int main(int argc, char** argv) {
  const char* task = argc > 1 ? argv[1] : "rosta";
  const double seconds = argc > 2 ? atof(argv[2]) : 20.0;
  const double rate = argc > 3 ? atof(argv[3]) : 1000.0;
  int rc = 2, converged = 1;
  tasc_kernel* kernel = NULL;
  tasc_sim* sim = NULL;
  double *q = NULL, *z = NULL, *y_ref = NULL, *cmd = NULL;
  unsigned char* valid = NULL;
  tasc_dimensions d;
  tasc_cycle_report report;
  tasc_kernel_settings ks;
  tasc_sim_settings ss;
  long cycles, k;
  int i;

  if (!(seconds > 0) || !(rate > 0)) {
    fprintf(stderr, "usage: %s [TASK [SECONDS [RATE_HZ]]]\n", argv[0]);
    return 2;
  }
  tasc_kernel_settings_init(&ks);
  tasc_sim_settings_init(&ss);
  CHECK(tasc_kernel_create(task, &ks, &kernel));
  CHECK(tasc_sim_create(task, &ss, &sim));
  CHECK(tasc_kernel_dimensions(kernel, &d));
  printf("task %s: chi_q %d, chi_f %d, chi_u %d, %d outputs, %d measurements, %d actuators\n", task, d.nq,
         d.nf, d.nu, d.ny, d.nz, d.na);

  /* All buffers before the loop; the loop itself allocates nothing. */
  q = calloc((size_t)d.nq, sizeof *q);
  z = calloc((size_t)d.nz, sizeof *z);
  valid = calloc((size_t)d.nz, 1);
  y_ref = calloc((size_t)d.ny, sizeof *y_ref);
  cmd = calloc((size_t)d.na, sizeof *cmd);
  if (!q || !z || !valid || !y_ref || !cmd) goto done;

  CHECK(tasc_sim_targets(sim, y_ref));
  CHECK(tasc_sim_read(sim, q, z, valid));
  CHECK(tasc_kernel_start(kernel, q, y_ref));

  cycles = lround(seconds * rate);
  for (k = 0; k <= cycles; ++k) {
    CHECK(tasc_sim_read(sim, q, z, valid));
    CHECK(tasc_kernel_step(kernel, q, z, valid, 1.0 / rate, cmd, &report));
    CHECK(tasc_sim_write(sim, cmd, 1.0 / rate));
  }

  printf("%-14s %12s %12s %12s %10s\n", "output", "reference", "final", "error", "tolerance");
  for (i = 0; i < d.ny; ++i) {
    tasc_output_info o;
    double final;
    int ok;
    CHECK(tasc_kernel_output_info(kernel, i, &o));
    if (o.measurement < 0) continue; /* only measured outputs are judged, as in tasc run */
    final = z[o.measurement];
    ok = valid[o.measurement] && fabs(final - y_ref[i]) <= o.tolerance;
    converged = converged && ok;
    printf("%-14s %12.6g %12.6g %12.3e %10.3g%s\n", o.name, y_ref[i], final, final - y_ref[i], o.tolerance,
           ok ? "" : "  NOT converged");
  }
  printf("%s: %s after %.2f s (%ld cycles), faults 0x%x, last |l| %.2e\n", task,
         converged ? "converged" : "NOT converged", tasc_sim_time(sim), cycles + 1, (unsigned)report.latched,
         report.resolution_residual);
  rc = converged ? 0 : 1;

done:
  free(q);
  free(z);
  free(valid);
  free(y_ref);
  free(cmd);
  tasc_sim_destroy(sim);
  tasc_kernel_destroy(kernel);
  return rc;
}
