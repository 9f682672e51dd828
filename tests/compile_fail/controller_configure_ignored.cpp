// expect: (ignoring return value|unused-result|nodiscard)
// A refused controller setting keeps the previous one: the caller must look at the status.
#pragma GCC diagnostic error "-Wunused-result"
#include "batdeck/control/oa_controller.hpp"

int main() {
    batdeck::control::OaController c;
    c.configure(batdeck::control::OaControllerSettings{});
    return 0;
}
