/* LD_PRELOAD interposer of MUMPS's dmumps_c, for looking at the KKT systems Ipopt factors:
 *   LD_PRELOAD=build/lib/libromopt_kkt_dump.so [ROMOPT_KKT_DUMP=dir] build/bin/bench_trajopt ...
 * prints on exit how many analyses (job 1), factorizations (job 2) and solves (job 3) MUMPS did
 * and their wall time; with ROMOPT_KKT_DUMP set it also writes each factored matrix
 * (dir/K<f>.txt: "n nz", then 1-based "i j value" triplets), its inertia as MUMPS found it
 * (dir/K<f>.info: "neg <INFOG(12)>") and the first right-hand side solved with it
 * (dir/b<f>.txt), for bench_kkt_ldl. The plugins are dlopen()ed, so MUMPS is looked up by name. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <dmumps_c.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static double g_seconds[4];
static int g_calls[4], g_factors, g_solved_current;

static double now(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static FILE* open_dump(const char* stem, int f, const char* ext) {
  const char* dir = getenv("ROMOPT_KKT_DUMP");
  if (!dir) return NULL;
  char name[4096];
  snprintf(name, sizeof name, "%s/%s%03d.%s", dir, stem, f, ext);
  FILE* out = fopen(name, "w");
  if (!out) fprintf(stderr, "kkt_dump: cannot write %s\n", name);
  return out;
}

void dmumps_c(DMUMPS_STRUC_C* id) {
  static void (*real)(DMUMPS_STRUC_C*) = NULL;
  if (!real) {
    void* lib = dlopen("libdmumps_seq-5.5.0.so", RTLD_NOW | RTLD_GLOBAL);
    if (!lib) lib = dlopen("libdmumps_seq.so", RTLD_NOW | RTLD_GLOBAL);
    if (lib) *(void**)(&real) = dlsym(lib, "dmumps_c");
    if (!real) {
      fprintf(stderr, "kkt_dump: MUMPS (libdmumps_seq) not found\n");
      abort();
    }
  }
  const int job = id->job;
  if (job == 2) {
    FILE* out = open_dump("K", g_factors, "txt");
    if (out) {
      fprintf(out, "%d %d\n", id->n, id->nz);
      for (int k = 0; k < id->nz; ++k) fprintf(out, "%d %d %.17g\n", id->irn[k], id->jcn[k], id->a[k]);
      fclose(out);
    }
  }
  if (job == 3 && !g_solved_current && g_factors > 0) {
    FILE* out = open_dump("b", g_factors - 1, "txt");
    if (out) {
      for (int i = 0; i < id->n; ++i) fprintf(out, "%.17g\n", id->rhs[i]);
      fclose(out);
    }
    g_solved_current = 1;
  }
  const double t0 = now();
  real(id);
  const int k = job >= 1 && job <= 3 ? job : 0;
  g_seconds[k] += now() - t0;
  ++g_calls[k];
  if (job == 2) {
    FILE* out = open_dump("K", g_factors, "info");
    if (out) {
      fprintf(out, "neg %d\n", id->infog[11]);
      fclose(out);
    }
    ++g_factors;
    g_solved_current = 0;
  }
}

__attribute__((destructor)) static void report(void) {
  static const char* what[4] = {"other", "analysis", "factorization", "solve"};
  for (int k = 1; k < 4; ++k)
    if (g_calls[k])
      fprintf(stderr, "kkt_dump: MUMPS %-13s %4d calls %8.4f s (%.3f ms each)\n", what[k], g_calls[k], g_seconds[k],
              1e3 * g_seconds[k] / g_calls[k]);
}
