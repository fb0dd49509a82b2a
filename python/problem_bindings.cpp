// armplan.Scenario and armplan.Problem.
#include "bindings.hpp"

namespace armplan::python {

void bind_problem(py::module_& m) {
  py::class_<Scenario>(m, "Scenario")
      .def_static("load", &resolve_scenario, py::arg("name_or_path"),
                  "A built-in name ('paper-free'), a suite instance ('obstacles/k2/3') or a YAML file")
      .def_static("from_yaml", &parse_scenario_yaml, py::arg("text"), py::arg("where") = "<string>")
      .def("to_yaml", &scenario_to_yaml)
      .def_readonly("name", &Scenario::name)
      .def_readonly("description", &Scenario::description)
      .def_property_readonly("links", [](const Scenario& s) { return s.robot.dof(); })
      .def_property_readonly("lengths", [](const Scenario& s) { return s.robot.lengths; })
      .def_property_readonly("masses", [](const Scenario& s) { return s.robot.masses; })
      .def_property_readonly("torque_limits", [](const Scenario& s) { return s.robot.torque_limits; })
      .def_property_readonly("gravity", [](const Scenario& s) { return s.robot.gravity; })
      .def_readonly("start_joints", &Scenario::start_joints)
      .def_property_readonly("goal", [](const Scenario& s) { return py::make_tuple(s.goal_x, s.goal_y); })
      .def_readonly("via_points", &Scenario::via_points)
      .def_property_readonly("obstacles",
                             [](const Scenario& s) {
                               py::list l;
                               for (const Circle& c : s.obstacles) l.append(py::make_tuple(c.x, c.y, c.radius));
                               return l;
                             })
      .def_property_readonly("weights",
                             [](const Scenario& s) {
                               return py::make_tuple(s.weights[0], s.weights[1], s.weights[2], s.weights[3]);
                             })
      .def_readonly("samples_per_segment", &Scenario::samples_per_segment)
      .def_readonly("verify_samples_per_segment", &Scenario::verify_samples_per_segment)
      .def_readonly("torque_tolerance", &Scenario::torque_tolerance)
      .def_readonly("clearance_tolerance", &Scenario::clearance_tolerance)
      .def_readonly("clearance_margin", &Scenario::clearance_margin)
      .def_readonly("torque_margin", &Scenario::torque_margin)
      .def_readonly("smoothing", &Scenario::smoothing)
      .def_readonly("exchange_rounds", &Scenario::exchange_rounds)
      .def_property_readonly("gene_names", &gene_names)
      .def("__repr__", [](const Scenario& s) { return "<armplan.Scenario '" + s.name + "'>"; });

  py::class_<PyProblem>(m, "Problem")
      .def(py::init([](const py::object& s) { return PyProblem(scenario_of(s)); }), py::arg("scenario"))
      .def_property_readonly("name", [](const PyProblem& p) { return p.get().name(); })
      .def_property_readonly("dimension", &PyProblem::dimension)
      .def_property_readonly("num_constraints", [](const PyProblem& p) { return p.get().num_constraints(); })
      .def_property_readonly("bounds",
                             [](const PyProblem& p) {
                               return py::make_tuple(to_array(p.get().lower()), to_array(p.get().upper()));
                             })
      .def_property_readonly("gene_names",
                             [](const PyProblem& p) {
                               std::vector<std::string> g;
                               for (int i = 0; i < p.dimension(); ++i) g.push_back(p.get().gene_name(i));
                               return g;
                             })
      .def_property_readonly("scenario", [](const PyProblem& p) { return p.trajectory().scenario(); })
      .def_property_readonly("budget",
                             [](const PyProblem& p) -> py::object {
                               if (!p.run()) return py::none();
                               return py::int_(p.run()->context->budget);
                             })
      .def_property_readonly("x0",
                             [](const PyProblem& p) -> py::object {
                               if (!p.run() || !p.run()->context->x0) return py::none();
                               return to_array(*p.run()->context->x0);
                             })
      .def_property_readonly("used",
                             [](const PyProblem& p) -> py::object {
                               if (!p.run()) return py::none();
                               p.get();
                               return py::int_(p.run()->context->used());
                             })
      .def("fitness", &PyProblem::fitness, py::arg("x"))
      .def("penalized_fitness", &PyProblem::penalized, py::arg("x"))
      .def("fitness_batch", &PyProblem::fitness_batch, py::arg("X"), py::arg("threads") = 0,
           py::arg("kernel") = "exact")
      .def("smooth", &PyProblem::smooth, py::arg("x"), py::arg("derivatives") = true)
      .def("criteria", &PyProblem::criteria, py::arg("x"))
      .def("verify", &PyProblem::verify, py::arg("x"))
      .def("acceptable",
           [](const PyProblem& p, const Array& a) {
             const std::vector<double> x = p.point(a);
             return p.get().acceptable(x.data());
           })
      .def("within_limits",
           [](const PyProblem& p, const Array& a, double max_alpha) -> py::object {
             const std::vector<double> x = p.point(a);
             if (!(max_alpha >= 1 && std::isfinite(max_alpha)))
               throw InputError("within_limits: max_alpha must be a finite number >= 1, got " +
                                std::to_string(max_alpha));
             const Retimable* retimable = capability<Retimable>(p.get());
             const Retimable::Retimed r =
                 retimable ? retimable->within_limits(x.data(), max_alpha) : Retimable::Retimed{};
             if (r.x.empty()) return py::none();
             return py::make_tuple(to_array(r.x), r.alpha);
           },
           py::arg("x"), py::arg("max_alpha") = 1.01)
      .def("time_scaled",
           [](const PyProblem& p, const Array& a, double alpha) -> py::object {
             const std::vector<double> x = p.point(a);
             if (!(alpha > 0 && std::isfinite(alpha)))
               throw InputError("time_scaled: alpha must be a finite number > 0, got " +
                                std::to_string(alpha));
             const std::vector<double> y = p.trajectory().time_scaled(x.data(), alpha);
             if (y.empty()) return py::none();
             return to_array(y);
           },
           py::arg("x"), py::arg("alpha"))
      .def_property_readonly("counts", &PyProblem::counts)
      .def("start_log", &PyProblem::start_log)
      .def("stop_log", &PyProblem::stop_log);
}

}  // namespace armplan::python
