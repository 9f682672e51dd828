// expect: division-free exact rounding needs an odd divisor or a power of two
// round_div with an even divisor that is not a power of two.
#include "batdeck/core/fixed.hpp"

int main() { return batdeck::round_div<6>(12); }
