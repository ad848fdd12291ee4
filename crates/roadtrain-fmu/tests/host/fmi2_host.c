/* A minimal FMI 2.0 co-simulation host, the same source for Linux (dlopen) and Windows
 * (LoadLibrary; cross-compiled with mingw-w64 and run under Wine by wine_check.py): it loads
 * an FMU's binary, instantiates it, sets the initial speed, steps the single-sine lane change
 * (1.5 deg at 0.4 Hz from t = 1 s, held over 10 ms steps) for 10 s and writes the articulation
 * angles after every step as CSV.
 *
 * Usage: fmi2_host BINARY RESOURCE_URI GUID VR_INITIAL_SPEED VR_STEER VR_PHI1 VR_PHI2 OUT.csv
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef _WIN32
#include <windows.h>
static void *load(const char *path) { return (void *)LoadLibraryA(path); }
static void *symbol(void *lib, const char *name) {
    return (void *)GetProcAddress((HMODULE)lib, name);
}
#else
#include <dlfcn.h>
static void *load(const char *path) { return dlopen(path, RTLD_NOW | RTLD_LOCAL); }
static void *symbol(void *lib, const char *name) { return dlsym(lib, name); }
#endif

typedef void *fmi2Component;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Boolean;
typedef int fmi2Status;
typedef struct {
    void (*logger)(void *, const char *, fmi2Status, const char *, const char *, ...);
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(void *, fmi2Status);
    void *componentEnvironment;
} fmi2CallbackFunctions;

typedef fmi2Component (*Instantiate)(const char *, int, const char *, const char *,
                                     const fmi2CallbackFunctions *, fmi2Boolean, fmi2Boolean);
typedef fmi2Status (*SetupExperiment)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real,
                                      fmi2Boolean, fmi2Real);
typedef fmi2Status (*OnInstance)(fmi2Component);
typedef fmi2Status (*Reals)(fmi2Component, const fmi2ValueReference *, size_t, fmi2Real *);
typedef fmi2Status (*SetReals)(fmi2Component, const fmi2ValueReference *, size_t,
                               const fmi2Real *);
typedef fmi2Status (*DoStep)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);
typedef void (*FreeInstance)(fmi2Component);

static void logger(void *env, const char *name, fmi2Status status, const char *category,
                   const char *message, ...) {
    (void)env;
    va_list args;
    va_start(args, message);
    fprintf(stderr, "[%s, status %d, %s] ", name, status, category);
    vfprintf(stderr, message, args);
    fprintf(stderr, "\n");
    va_end(args);
}

static void *need(void *lib, const char *name) {
    void *f = symbol(lib, name);
    if (!f) {
        fprintf(stderr, "fmi2_host: the binary has no %s\n", name);
        exit(2);
    }
    return f;
}

static double steer(double t) {
    const double pi = 3.14159265358979323846;
    if (t >= 1.0 && t <= 1.0 + 1.0 / 0.4) {
        return 1.5 * pi / 180.0 * sin(2.0 * pi * 0.4 * (t - 1.0));
    }
    return 0.0;
}

int main(int argc, char **argv) {
    if (argc != 9) {
        fprintf(stderr, "usage: fmi2_host BINARY RESOURCE_URI GUID VR_INITIAL_SPEED VR_STEER "
                        "VR_PHI1 VR_PHI2 OUT.csv\n");
        return 2;
    }
    void *lib = load(argv[1]);
    if (!lib) {
        fprintf(stderr, "fmi2_host: cannot load %s\n", argv[1]);
        return 2;
    }
    Instantiate instantiate = (Instantiate)need(lib, "fmi2Instantiate");
    SetupExperiment setup = (SetupExperiment)need(lib, "fmi2SetupExperiment");
    OnInstance enter = (OnInstance)need(lib, "fmi2EnterInitializationMode");
    OnInstance leave = (OnInstance)need(lib, "fmi2ExitInitializationMode");
    OnInstance terminate = (OnInstance)need(lib, "fmi2Terminate");
    Reals get = (Reals)need(lib, "fmi2GetReal");
    SetReals set = (SetReals)need(lib, "fmi2SetReal");
    DoStep step = (DoStep)need(lib, "fmi2DoStep");
    FreeInstance release = (FreeInstance)need(lib, "fmi2FreeInstance");

    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    fmi2Component c = instantiate("ems", 1 /* fmi2CoSimulation */, argv[3], argv[2],
                                  &callbacks, 0, 0);
    if (!c) {
        fprintf(stderr, "fmi2_host: fmi2Instantiate failed\n");
        return 1;
    }
    fmi2ValueReference speed = (fmi2ValueReference)atoi(argv[4]);
    fmi2ValueReference steer_vr = (fmi2ValueReference)atoi(argv[5]);
    fmi2ValueReference phi[2] = {(fmi2ValueReference)atoi(argv[6]),
                                 (fmi2ValueReference)atoi(argv[7])};
    const double u = 80.0 / 3.6, h = 0.01;
    if (setup(c, 0, 0.0, 0.0, 0, 0.0) || set(c, &speed, 1, &u) || enter(c) || leave(c)) {
        fprintf(stderr, "fmi2_host: initialisation failed\n");
        return 1;
    }
    FILE *out = fopen(argv[8], "w");
    if (!out) {
        fprintf(stderr, "fmi2_host: cannot write %s\n", argv[8]);
        return 1;
    }
    fprintf(out, "t_s,phi1_rad,phi2_rad\n");
    for (int k = 0; k < 1000; k++) {
        double t = k * h, a = steer(t), v[2];
        if (set(c, &steer_vr, 1, &a) || step(c, t, h, 1) || get(c, phi, 2, v)) {
            fprintf(stderr, "fmi2_host: step %d failed\n", k);
            return 1;
        }
        fprintf(out, "%.17g,%.17g,%.17g\n", (k + 1) * h, v[0], v[1]);
    }
    fclose(out);
    terminate(c);
    release(c);
    return 0;
}
