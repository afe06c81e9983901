/* The tasc C API: embed the real-time kernel of a compiled task in a C program (a
 * controller process, a PLC runtime, a mex function).
 *
 *   tasc_kernel_settings s;
 *   tasc_kernel_settings_init(&s);
 *   tasc_kernel* k;
 *   if (tasc_kernel_create("rosta", &s, &k) != TASC_OK) puts(tasc_last_error());
 *   tasc_kernel_start(k, q, y_ref);
 *   every period: tasc_kernel_step(k, q, z, valid, dt, command, &report);
 *     (or, with each reading's age and whether it is new:
 *      tasc_kernel_step_aged(k, q, z, valid, age, fresh, dt, command, &report))
 *   tasc_kernel_destroy(k);
 *
 * Every call returns a tasc_status; on failure tasc_last_error() tells what was wrong
 * (a per-thread, fixed-size message that is valid until the next failing call on that
 * thread). All memory is allocated by tasc_kernel_create: tasc_kernel_step and the
 * setters do not allocate, lock or block. Arrays are double[n] of the sizes reported by
 * tasc_kernel_dimensions (chi_q nq, z nz, commands na, outputs ny, ...).
 *
 * The simulated cell (tasc_sim_*) is the built-in simulated robot (hal's sim backend)
 * with the task's simulated sensors, to try a kernel without hardware. */
#ifndef TASC_TASC_H
#define TASC_TASC_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* 2: tasc_kernel_step_aged and tasc_cycle_report.stale (the report grew: rebuild callers). */
#define TASC_C_API_VERSION 2

typedef enum tasc_status {
  TASC_OK = 0,
  TASC_ERROR_INVALID_ARGUMENT = 1, /* a NULL pointer, a value out of range */
  TASC_ERROR_UNKNOWN_NAME = 2,     /* no task, coordinate, output or parameter of that name */
  TASC_ERROR_NON_FINITE = 3,       /* NaN or Inf where a number is needed */
  TASC_ERROR_FAULT = 4,            /* the kernel has a latched fault: commands are zero */
  TASC_ERROR_NOT_STARTED = 5,      /* tasc_kernel_step before tasc_kernel_start */
  TASC_ERROR_RESOLUTION = 6,       /* chi_f could not be resolved from the loop constraints */
  TASC_ERROR_INTERNAL = 7          /* out of memory or another unexpected failure */
} tasc_status;

/* Kernel faults (bits of tasc_cycle_report.faults / .latched). */
#define TASC_FAULT_NON_FINITE_INPUT 0x1u
#define TASC_FAULT_IMPLAUSIBLE_MEASUREMENT 0x2u
#define TASC_FAULT_RESOLUTION 0x4u
#define TASC_FAULT_SINGULAR_LOOP 0x8u
#define TASC_FAULT_NON_FINITE_COMMAND 0x10u
#define TASC_FAULT_PERIOD 0x20u                  /* dt <= 0, not finite or above 10 periods */
#define TASC_FAULT_IMPLAUSIBLE_ROBOT_STATE 0x40u /* chi_q outside the task's ranges (with margin) */

typedef struct tasc_kernel tasc_kernel;
typedef struct tasc_sim tasc_sim;

typedef struct tasc_kernel_settings {
  double gain;                   /* K_p of every output, 1/s (default 2) */
  double max_joint_velocity;     /* rad/s (default 1) */
  double max_joint_acceleration; /* rad/s^2 (default 10) */
  double max_wheel_velocity;     /* rad/s (default 5) */
  double max_wheel_acceleration; /* rad/s^2 (default 20) */
  /* Estimated chi_u: comma-separated group or coordinate names, "default" (the task's
   * first uncertainty group, the default) or "none". */
  const char* estimate;
  double estimator_initial_std; /* prior std of each estimated coordinate, m or rad (0.02) */
  double measurement_std;       /* estimator's measurement std, in units of each tolerance (0.1) */
  double period;                /* nominal period of tasc_kernel_step, s (0.001); a dt <= 0 or above
                                   10 periods is a fault (TASC_FAULT_PERIOD) */
} tasc_kernel_settings;

typedef struct tasc_dimensions {
  int nq; /* robot coordinates chi_q */
  int nf; /* feature coordinates chi_f */
  int nu; /* uncertainty coordinates chi_u */
  int ny; /* outputs y */
  int nz; /* measurements z */
  int np; /* tunable parameters */
  int na; /* actuator commands (joints, then left and right wheel) */
  int nloops;
} tasc_dimensions;

typedef struct tasc_cycle_report {
  uint32_t faults;  /* raised in this cycle */
  uint32_t latched; /* since the last tasc_kernel_reset_faults */
  int resolution_iterations;
  double resolution_residual; /* max |l| at chi_f_hat */
  int estimator_used;         /* measurements used by the estimator */
  int active_outputs;
  double sigma_min, damping; /* of the weighted least-squares solve */
  int stale; /* valid measurements not used in this cycle: older than the kernel's max measurement
                age (0.2 s) or its history (256 cycles); 0 unless readings have an age
                (tasc_kernel_step_aged) */
} tasc_cycle_report;

typedef enum tasc_name_kind {
  TASC_ROBOT = 0,
  TASC_FEATURE = 1,
  TASC_UNCERTAINTY = 2,
  TASC_OUTPUT = 3,
  TASC_MEASUREMENT = 4,
  TASC_PARAMETER = 5 /* tunable parameters, in the order of the parameter vector */
} tasc_name_kind;

typedef enum tasc_state_kind {
  TASC_STATE_FEATURES = 0,      /* chi_f_hat, nf */
  TASC_STATE_UNCERTAINTY = 1,   /* chi_u_hat, nu */
  TASC_STATE_OUTPUTS = 2,       /* model outputs y, ny */
  TASC_STATE_DESIRED_RATES = 3, /* ydot_desired, ny */
  TASC_STATE_REFERENCE = 4,     /* y_d, ny */
  TASC_STATE_PARAMETERS = 5     /* tunable parameters, np */
} tasc_state_kind;

/* ----- errors and tasks ---------------------------------------------------------------- */
const char* tasc_last_error(void);
const char* tasc_status_string(tasc_status s);
int tasc_task_count(void);
const char* tasc_task_name(int index); /* NULL outside 0..count-1 */

/* ----- the kernel ------------------------------------------------------------------------ */
void tasc_kernel_settings_init(tasc_kernel_settings* s);
/* settings NULL: the defaults. */
tasc_status tasc_kernel_create(const char* task, const tasc_kernel_settings* settings, tasc_kernel** out);
void tasc_kernel_destroy(tasc_kernel* k); /* NULL is fine */
tasc_status tasc_kernel_dimensions(const tasc_kernel* k, tasc_dimensions* d);
/* Name of entry `index` of a kind (NULL if out of range), and the index of a name. */
const char* tasc_kernel_name(const tasc_kernel* k, tasc_name_kind kind, int index);
tasc_status tasc_kernel_index(const tasc_kernel* k, tasc_name_kind kind, const char* name, int* index);

typedef struct tasc_output_info {
  const char* name;
  const char* unit;
  double tolerance; /* |y - y_d| counted as converged */
  int measurement;  /* index into z of the sensor that measures it, -1: none */
} tasc_output_info;
tasc_status tasc_kernel_output_info(const tasc_kernel* k, int output, tasc_output_info* info);

/* Resolves chi_f at q (nq) and sets the references (start and target) to y_ref (ny). */
tasc_status tasc_kernel_start(tasc_kernel* k, const double* q, const double* y_ref);
/* One cycle: q (nq), z (nz), valid (nz bytes, non-zero = the sensor sees), dt seconds;
 * command (na) out; report may be NULL. TASC_ERROR_FAULT: a fault is latched and the
 * commands are zero (non-finite or implausible inputs raise one). */
tasc_status tasc_kernel_step(tasc_kernel* k, const double* q, const double* z, const unsigned char* valid,
                             double dt, double* command, tasc_cycle_report* report);
/* One cycle, as tasc_kernel_step, with each reading's age and whether it is a new sample:
 *   age   (nz) s, how old each reading is at this cycle's time (captured at now - age);
 *         every entry finite and >= 0 (0 for one captured now; an invalid reading's age is not
 *         used but must be a number too); NULL: all 0.
 *   fresh (nz bytes) non-zero: a new sample this cycle; zero: the last sample, held between the
 *         frames of a slower sensor (the controller uses it, the estimator does not); NULL: all new.
 * A valid reading older than the kernel's max measurement age (0.2 s) or than its model history
 * reaches (256 cycles; it starts with the first aged reading) is not used in this cycle: its
 * outputs drop out as with an occlusion, report->stale counts it; not a fault. One with an age
 * is compensated for the robot's own motion since its capture (docs/kernel.md).
 * An age that is NaN or infinite (TASC_ERROR_NON_FINITE) or negative (TASC_ERROR_INVALID_ARGUMENT)
 * is refused before the kernel runs: the message names its index and measurement, the commands
 * are zero and no fault is latched. */
tasc_status tasc_kernel_step_aged(tasc_kernel* k, const double* q, const double* z,
                                  const unsigned char* valid, const double* age, const unsigned char* fresh,
                                  double dt, double* command, tasc_cycle_report* report);
tasc_status tasc_kernel_reset_faults(tasc_kernel* k);

/* Run-time changes, applied from the next cycle. */
tasc_status tasc_kernel_set_reference(tasc_kernel* k, const double* y_target); /* ny */
tasc_status tasc_kernel_set_gain(tasc_kernel* k, int output, double kp);
tasc_status tasc_kernel_set_output_weight(tasc_kernel* k, int output, double weight); /* 0: off */
tasc_status tasc_kernel_set_actuator_weight(tasc_kernel* k, int actuator, double weight);
tasc_status tasc_kernel_set_parameter(tasc_kernel* k, const char* name, double value);

/* State into `out` of `n` doubles (n must be the size of that state). */
tasc_status tasc_kernel_state(const tasc_kernel* k, tasc_state_kind kind, double* out, int n);

/* ----- the simulated cell ------------------------------------------------------------------ */
typedef struct tasc_sim_settings {
  double disturbance; /* true chi_u = nominal + U(-d, d), m or rad (default 0.005) */
  uint64_t seed;      /* (default 1) */
  double noise;       /* measurement noise std, in units of each tolerance (default 0) */
} tasc_sim_settings;

void tasc_sim_settings_init(tasc_sim_settings* s);
tasc_status tasc_sim_create(const char* task, const tasc_sim_settings* settings, tasc_sim** out);
void tasc_sim_destroy(tasc_sim* s);
/* The taught references (ny) and the robot's drives and sensors now. */
tasc_status tasc_sim_targets(const tasc_sim* s, double* y_ref);
tasc_status tasc_sim_read(tasc_sim* s, double* q, double* z, unsigned char* valid);
/* Velocity commands (na) held for dt seconds of simulated time. */
tasc_status tasc_sim_write(tasc_sim* s, const double* command, double dt);
double tasc_sim_time(const tasc_sim* s);

#ifdef __cplusplus
}
#endif

#endif /* TASC_TASC_H */
