// auger._auger: a DEM conveyor run's outputs as the reduced model's calibration reads them: the start-up transient
// of a full-conveyor run (samples.csv averaged into windows of whole revolutions) with its contact parameters.
#include <pybind11/stl.h>

#include "auger/calib/transient_calibration.hpp"
#include "bindings.hpp"

namespace auger::python {

void bind_dem_records(py::module_& m) {
  m.def(
      "read_dem_transient",
      [](const std::string& run_dir, const std::vector<std::string>& contacts, int revolutions_per_window) {
        const auto run = calib::read_dem_transient_run(run_dir, contacts, revolutions_per_window);
        const auto& o = run.observation;
        py::dict d;
        d["name"] = o.name;
        d["start_times_s"] = o.schedule.start_times_s;
        d["speeds_rpm"] = o.schedule.speeds_rpm;
        d["window_s"] = o.window_s;
        d["window_end_s"] = o.window_end_s;
        d["mass_flow_kg_s"] = o.mass_flow_kg_s;
        d["conveying_holdup_kg"] = o.conveying_holdup_kg;
        d["contact_settings"] = run.contact_settings;
        d["end_holdup_per_pitch_kg"] = run.end_holdup_per_pitch_kg;
        return d;
      },
      py::arg("run_dir"), py::arg("contacts"), py::arg("revolutions_per_window"),
      "A full-conveyor start-up run (run.json, samples.csv) as windows of whole revolutions.");
}

}  // namespace auger::python
