// control_tankline: runs every shipped controller on the 6-DoF truth plant, tank-line pass, clean and
// with current + noise, and prints the table of docs/control.md.
//   control_tankline [--rate HZ] [--duration S] [--seed N] [controller names...]
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "netpen/control/load.hpp"
#include "netpen/model/thruster_allocation.hpp"
#include "tankline.hpp"

using namespace netpen;

int main(int argc, char** argv) {
  double rate = 50.0, duration = control::eval::TanklineCase{}.duration_s;
  unsigned seed = 7;
  std::vector<std::string> names;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--rate" && i + 1 < argc) rate = std::atof(argv[++i]);
    else if (a == "--duration" && i + 1 < argc) duration = std::atof(argv[++i]);
    else if (a == "--seed" && i + 1 < argc) seed = static_cast<unsigned>(std::atoi(argv[++i]));
    else names.push_back(a);
  }
  if (names.empty()) names = {"nfc", "nfc-consistent", "pid", "nfc-dob", "stsmc"};
  try {
    const model::VehicleParams vehicle =
        model::load_vehicle_params(std::filesystem::path(NETPEN_CONFIG_DIR) / "vehicles" / "bluerov2.yaml");
    const model::ThrustAllocator allocator(vehicle.geometry, vehicle.t200, vehicle.allocation);
    const control::WrenchLimiter limiter = control::WrenchLimiter::from_allocator(allocator);
    std::printf("tank-line, 6-DoF truth plant (bluerov2.yaml), control %.0f Hz, %.0f s, seed %u\n", rate, duration, seed);
    std::printf("| case | controller | MAE x (mm) | MAE z (mm) | MAE yaw (mrad) | max abs x (mm) | RMS thrust (N) | energy (J) | chatter (1/s) | saturated (%%) |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
    for (int k = 0; k < 2; ++k) {
      control::eval::TanklineCase c = k == 0 ? control::eval::TanklineCase{} : control::eval::current_and_noise_case();
      c.control_rate_hz = rate;
      c.duration_s = duration;
      c.seed = seed;
      for (const auto& n : names) {
        auto ctrl = control::load_controller(control::resolve_controller(n), limiter);
        const auto r = control::eval::run_tankline(*ctrl, vehicle, c);
        std::printf("| %s | %s | %.2f | %.2f | %.2f | %.2f | %.2f | %.1f | %.3f | %.1f |\n", k == 0 ? "clean" : "current+noise",
                    n.c_str(), 1e3 * r.mae_x_m, 1e3 * r.mae_z_m, 1e3 * r.mae_yaw_rad, 1e3 * r.max_abs_x_m, r.rms_thrust_N,
                    r.energy_J, r.chatter_per_s, 100.0 * r.saturated_fraction);
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "control_tankline: %s\n", e.what());
    return 1;
  }
  return 0;
}
