// Downstream use of batdeck: C++20 must come from the batdeck::batdeck target itself.
#include <batdeck/batdeck.hpp>

static_assert(__cplusplus >= 202002L, "batdeck::batdeck must request C++20");

#include <cstring>

int main() {
    batdeck::reference_pipeline p;
    static_cast<void>(p);
    // batdeck_VERSION of the package (find_package or add_subdirectory) is the headers' version
    return std::strcmp(batdeck::version_string, BATDECK_PACKAGE_VERSION) == 0 ? 0 : 1;
}
