// The shared driver behaviour suites (tests/support/driver_behaviour.hpp) against the small
// register-model fakes. The sim board instantiates the same suites against its emulators.
#include "tests/support/card_fakes.hpp"
#include "tests/support/driver_behaviour.hpp"

namespace {
using Fakes = ::testing::Types<exo::test::CardFakes>;
}  // namespace

namespace exo::test::behaviour {
INSTANTIATE_TYPED_TEST_SUITE_P(Fakes, AtMio16Behaviour, Fakes);
INSTANTIATE_TYPED_TEST_SUITE_P(Fakes, AtAo10Behaviour, Fakes);
INSTANTIATE_TYPED_TEST_SUITE_P(Fakes, Tech80Behaviour, Fakes);
INSTANTIATE_TYPED_TEST_SUITE_P(Fakes, Trc004Behaviour, Fakes);
INSTANTIATE_TYPED_TEST_SUITE_P(Fakes, AdacFtBehaviour, Fakes);
}  // namespace exo::test::behaviour
