// SPDX-License-Identifier: Apache-2.0
// The batdeck Python module's entry point (batdeck._batdeck; the package is python/batdeck/).

#include "bindings.hpp"

#include <batdeck/version.hpp>

namespace batdeck_python {

namespace {
// set once at import and never released (no destructor runs after the interpreter ends)
py::handle& parse_error_type() {
    static py::handle type;
    return type;
}
}  // namespace

void raise_parse_error(const batdeck::host::ParseError& e) {
    py::object exc = parse_error_type()(e.message());
    exc.attr("file") = e.file;
    exc.attr("line") = e.line;
    exc.attr("column") = e.column;
    exc.attr("kind") = std::string(batdeck::host::to_string(e.kind));
    exc.attr("reason") = e.reason;
    PyErr_SetObject(parse_error_type().ptr(), exc.ptr());
    throw py::error_already_set();
}

}  // namespace batdeck_python

PYBIND11_MODULE(_batdeck, m) {
    namespace py = pybind11;
    m.doc() = "batdeck's firmware code (pipelines, controller), recording formats and simulator";
    // the release (include/batdeck/version.hpp), as the CMake package and the tools report it
    m.attr("__version__") = BATDECK_VERSION_STRING;
    auto& type = batdeck_python::parse_error_type();
    type =
        py::handle(PyErr_NewExceptionWithDoc("batdeck.ParseError",
                                             "A recording was refused: the message is "
                                             "file:line:column: reason; the attributes file, line, "
                                             "column, kind and reason hold the parts.",
                                             PyExc_ValueError, nullptr));
    m.attr("ParseError") = py::reinterpret_borrow<py::object>(type);
    batdeck_python::bind_pipelines(m);
    batdeck_python::bind_controller(m);
    batdeck_python::bind_recordings(m);
    py::module_ sim = m.def_submodule("sim", "the echo and flight simulator");
    batdeck_python::bind_sim(sim);
}
