// Downstream use of batdeck: C++20 must come from the batdeck::batdeck target itself.
#include <batdeck/batdeck.hpp>

static_assert(__cplusplus >= 202002L, "batdeck::batdeck must request C++20");

int main() {
    batdeck::reference_pipeline p;
    static_cast<void>(p);
    return 0;
}
