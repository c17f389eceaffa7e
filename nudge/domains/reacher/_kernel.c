/* The control loop of one reacher tracking on C doubles: nudge.domains.reacher.single's kernel.
 *
 * Why C: one trajectory is 50 control steps of 2 RK4 substeps, 400 evaluations of the arm's dynamics of
 * ~40 floating-point operations each; as Python floats, all inlined, that is ~500 us (MuJoCo's loop:
 * ~800 us), as numpy on one trajectory ~11 ms (a call per operation), here ~10 us. The
 * arithmetic is BatchTracker's (nudge/domains/reacher/batch.py) for one item, term by term, and the
 * dynamics are nudge.domains.reacher.dynamics.identify's, passed in (ArmDynamics.packed); the controller's
 * gains and the integrator's step come from nudge.domains.reacher.sim, passed in too.
 *
 * The loop gives up (returns False, the caller asks MuJoCo) where the identified model stops being
 * MuJoCo's: the elbow past `clear` at any point where RK4 evaluates the dynamics (the joint limit's
 * constraint), or a state or acceleration MuJoCo's own checks would reset (non-finite or beyond 1e10,
 * mjMAXVAL). The GIL is released while it runs.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>

/* MuJoCo's mj_checkPos/Vel/Acc reset the simulation past this magnitude (mjMAXVAL). */
#define MAXVAL 1e10

/* The identified dynamics, in the order of ArmDynamics.packed. */
typedef struct {
    /* mass matrix M(q2) = A + B cos q2 + C sin q2: entries 00, 01, 11 of A, then B, then C */
    double a00, a01, a11, b00, b01, b11, c00, c01, c11;
    /* joint damping of joint0, joint1 (N m s / rad) */
    double damp0, damp1;
    /* motor gear (N m per unit of action) */
    double gear0, gear1;
    /* control range of each motor */
    double low0, low1, high0, high1;
} Arm;

/* M's three entries and the Coriolis/centrifugal force of both joints at elbow angle q1, velocities v0, v1
 * (BatchTracker._terms). */
static void terms(const Arm *k, double q1, double v0, double v1, double *m00, double *m01, double *m11,
                  double *c0, double *c1)
{
    double c = cos(q1), s = sin(q1);
    *m00 = k->a00 + k->b00 * c + k->c00 * s;
    *m01 = k->a01 + k->b01 * c + k->c01 * s;
    *m11 = k->a11 + k->b11 * c + k->c11 * s;
    double d00 = k->c00 * c - k->b00 * s, d01 = k->c01 * c - k->b01 * s, d11 = k->c11 * c - k->b11 * s;
    *c0 = v1 * (d00 * v0 + d01 * v1);
    *c1 = v1 * (d01 * v0 + d11 * v1) - 0.5 * (d00 * v0 * v0 + 2.0 * d01 * v0 * v1 + d11 * v1 * v1);
}

/* qacc of both joints under joint torques t0, t1 (BatchTracker._accel); 0 where MuJoCo would reset. */
static int accel(const Arm *k, double q1, double v0, double v1, double t0, double t1, double *a0, double *a1)
{
    double m00, m01, m11, c0, c1;
    terms(k, q1, v0, v1, &m00, &m01, &m11, &c0, &c1);
    double r0 = t0 - k->damp0 * v0 - c0, r1 = t1 - k->damp1 * v1 - c1;
    double det = m00 * m11 - m01 * m01;
    *a0 = (m11 * r0 - m01 * r1) / det;
    *a1 = (m00 * r1 - m01 * r0) / det;
    return fabs(*a0) < MAXVAL && fabs(*a1) < MAXVAL;
}

static double clip(double x, double low, double high) { return x < low ? low : (x > high ? high : x); }

/* The state is one the identified model tracks as MuJoCo does (written so that NaN fails). */
static int in_reach(double q0, double q1, double v0, double v1, double clear)
{
    return fabs(q1) <= clear && fabs(q0) < MAXVAL && fabs(v0) < MAXVAL && fabs(v1) < MAXVAL;
}

/* Tracks `steps` control steps from (q0, q1, v0, v1); writes angles and rates (steps + 1, 2) and the raw
 * (unclipped) actions (steps, 2). Returns 0 where it gave up (see the top of the file). */
static int run(const Arm *k, const double *base, long steps, double q0, double q1, double v0, double v1,
               double kp, double kd, double h, int frame_skip, double clear, double *angles, double *rates,
               double *raw)
{
    if (!in_reach(q0, q1, v0, v1, clear))
        return 0;
    for (long t = 0; t < steps; t++) {
        angles[2 * t] = q0, angles[2 * t + 1] = q1, rates[2 * t] = v0, rates[2 * t + 1] = v1;
        double x0 = base[2 * t] - kp * q0 - kd * v0, x1 = base[2 * t + 1] - kp * q1 - kd * v1;
        double m00, m01, m11, c0, c1;
        terms(k, q1, v0, v1, &m00, &m01, &m11, &c0, &c1);
        double u0 = (m00 * x0 + m01 * x1 + c0 + k->damp0 * v0) * (1.0 / k->gear0);
        double u1 = (m01 * x0 + m11 * x1 + c1 + k->damp1 * v1) * (1.0 / k->gear1);
        raw[2 * t] = u0, raw[2 * t + 1] = u1;
        double t0 = k->gear0 * clip(u0, k->low0, k->high0), t1 = k->gear1 * clip(u1, k->low1, k->high1);
        for (int sub = 0; sub < frame_skip; sub++) {  /* MuJoCo's RK4: qpos integrated with each stage's qvel */
            double k1a0, k1a1, k2a0, k2a1, k3a0, k3a1, k4a0, k4a1;
            if (!accel(k, q1, v0, v1, t0, t1, &k1a0, &k1a1))
                return 0;
            double k2q1 = q1 + 0.5 * h * v1, k2v0 = v0 + 0.5 * h * k1a0, k2v1 = v1 + 0.5 * h * k1a1;
            if (!(fabs(k2q1) <= clear) || !accel(k, k2q1, k2v0, k2v1, t0, t1, &k2a0, &k2a1))
                return 0;
            double k3q1 = q1 + 0.5 * h * k2v1, k3v0 = v0 + 0.5 * h * k2a0, k3v1 = v1 + 0.5 * h * k2a1;
            if (!(fabs(k3q1) <= clear) || !accel(k, k3q1, k3v0, k3v1, t0, t1, &k3a0, &k3a1))
                return 0;
            double k4q1 = q1 + h * k3v1, k4v0 = v0 + h * k3a0, k4v1 = v1 + h * k3a1;
            if (!(fabs(k4q1) <= clear) || !accel(k, k4q1, k4v0, k4v1, t0, t1, &k4a0, &k4a1))
                return 0;
            q0 = q0 + h / 6 * (v0 + 2 * k2v0 + 2 * k3v0 + k4v0);
            q1 = q1 + h / 6 * (v1 + 2 * k2v1 + 2 * k3v1 + k4v1);
            v0 = v0 + h / 6 * (k1a0 + 2 * k2a0 + 2 * k3a0 + k4a0);
            v1 = v1 + h / 6 * (k1a1 + 2 * k2a1 + 2 * k3a1 + k4a1);
            if (!in_reach(q0, q1, v0, v1, clear))
                return 0;
        }
    }
    angles[2 * steps] = q0, angles[2 * steps + 1] = q1, rates[2 * steps] = v0, rates[2 * steps + 1] = v1;
    return 1;
}

static int sized(const Py_buffer *b, Py_ssize_t doubles, const char *name)
{
    if (b->len == doubles * (Py_ssize_t)sizeof(double))
        return 1;
    PyErr_Format(PyExc_ValueError, "%s holds %zd bytes; expected %zd float64", name, b->len, doubles);
    return 0;
}

static PyObject *track(PyObject *self, PyObject *args)
{
    Py_buffer base, arm, angles, rates, raw;
    double q0, q1, v0, v1, kp, kd, h, clear;
    int frame_skip, ok = 0;
    (void)self;
    if (!PyArg_ParseTuple(args, "y*y*w*w*w*ddddddddi:track", &base, &arm, &angles, &rates, &raw, &q0, &q1, &v0,
                          &v1, &kp, &kd, &h, &clear, &frame_skip))
        return NULL;
    long steps = (long)(base.len / (2 * (Py_ssize_t)sizeof(double)));
    int valid = sized(&base, 2 * steps, "base") && sized(&arm, sizeof(Arm) / sizeof(double), "arm") &&
                sized(&angles, 2 * (steps + 1), "angles") && sized(&rates, 2 * (steps + 1), "rates") &&
                sized(&raw, 2 * steps, "raw");
    if (valid) {
        Arm k;
        memcpy(&k, arm.buf, sizeof k);
        Py_BEGIN_ALLOW_THREADS
        ok = run(&k, (const double *)base.buf, steps, q0, q1, v0, v1, kp, kd, h, frame_skip, clear,
                 (double *)angles.buf, (double *)rates.buf, (double *)raw.buf);
        Py_END_ALLOW_THREADS
    }
    PyBuffer_Release(&base), PyBuffer_Release(&arm), PyBuffer_Release(&angles), PyBuffer_Release(&rates);
    PyBuffer_Release(&raw);
    if (!valid)
        return NULL;
    return PyBool_FromLong(ok);
}

static PyMethodDef methods[] = {
    {"track", track, METH_VARARGS,
     "track(base, arm, angles, rates, raw, q0, q1, v0, v1, kp, kd, timestep, clear, frame_skip) -> bool\n\n"
     "Contiguous float64 buffers: base (T-1, 2) of sim.feed_forward, arm ArmDynamics.packed (17,);\n"
     "writes angles, rates (T, 2) and raw actions (T-1, 2). False: gave up, track with MuJoCo."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "nudge.domains.reacher._kernel",
                                    "One reacher tracking on C doubles (see nudge.domains.reacher.single).", -1,
                                    methods, NULL, NULL, NULL, NULL};

PyMODINIT_FUNC PyInit__kernel(void) { return PyModule_Create(&module); }
