// expect: batdeck/sim/scene\.hpp: No such file or directory
// The simulator wing has its own include root (sim/include/), apart from the firmware library's.
#include <batdeck/batdeck.hpp>
#include <batdeck/sim/scene.hpp>

int main() { return 0; }
