#include "ipopt_kkt_solver.h"

#include <dlfcn.h>

#include <filesystem>
#include <mutex>

namespace romopt::plugins::ipopt {

namespace {

using SetLayout = void (*)(int, int);
using Fallbacks = long (*)();
Fallbacks g_fallbacks = nullptr, g_reanalyses = nullptr;

// The library in the folder ipopt/ beside this plugin's .so, loaded once (RTLD_GLOBAL: Ipopt's
// dlopen("libhsl.so") then finds it by its SONAME).
SetLayout load(std::string& error) {
  static std::once_flag once;
  static SetLayout set_layout = nullptr;
  static std::string load_error;
  std::call_once(once, [] {
    Dl_info info{};
    if (!dladdr(reinterpret_cast<void*>(&load), &info) || !info.dli_fname) {
      load_error = "cannot locate the ipopt plugin's own file (dladdr)";
      return;
    }
    const std::string path = (std::filesystem::path(info.dli_fname).parent_path() / "ipopt" / "libromopt_ipopt_kkt.so").string();
    void* h = dlopen(path.c_str(), RTLD_NOW | RTLD_GLOBAL);
    if (!h) {
      const char* e = dlerror();
      load_error = "kkt_solver \"block_ldl\": cannot load " + path + ": " + (e ? e : "unknown error");
      return;
    }
    set_layout = reinterpret_cast<SetLayout>(dlsym(h, "romopt_kkt_set_layout"));
    g_fallbacks = reinterpret_cast<Fallbacks>(dlsym(h, "romopt_kkt_fallbacks"));
    g_reanalyses = reinterpret_cast<Fallbacks>(dlsym(h, "romopt_kkt_reanalyses"));
    if (!set_layout || !g_fallbacks || !g_reanalyses) {
      set_layout = nullptr;
      load_error = "kkt_solver \"block_ldl\": " + path +
                   " lacks romopt_kkt_set_layout, romopt_kkt_fallbacks or romopt_kkt_reanalyses";
    }
  });
  error = load_error;
  return set_layout;
}

}  // namespace

long block_ldl_fallbacks() { return g_fallbacks ? g_fallbacks() : 0; }

long block_ldl_reanalyses() { return g_reanalyses ? g_reanalyses() : 0; }

bool is_kkt_solver(const std::string& name) { return name == "mumps" || name == "block_ldl"; }

bool use_block_ldl(Ipopt::IpoptApplication& app, const optim::NlpProblem& problem, std::string& error) {
  const SetLayout set_layout = load(error);
  if (!set_layout) return false;
  // Ipopt's augmented system: the free variables x (a variable with x_l == x_u is fixed and
  // removed), a slack per inequality row (g_l < g_u), then the multipliers of the equalities and
  // of the inequalities.
  const optim::NlpBounds b(problem);
  int free = 0, inequalities = 0;
  for (int i = 0; i < b.x_lb.size(); ++i) free += !(b.x_lb(i) == b.x_ub(i));
  for (int i = 0; i < b.g_lb.size(); ++i) inequalities += !(b.g_lb(i) == b.g_ub(i));
  const int m = static_cast<int>(b.g_lb.size());
  set_layout(free + inequalities + m, free + inequalities);
  auto ol = app.Options();
  ol->SetStringValue("linear_solver", "ma27");
  ol->SetStringValue("linear_system_scaling", "none");  // MA27's default, MC19, is not there
  return true;
}

}  // namespace romopt::plugins::ipopt
