// The contact-law scene keys (particles./walls. contact_law, youngs_modulus, poisson_ratio) reach the
// scene's ContactModel, and bad values are refused naming the key. The law itself is tested on
// code-built scenes in hertz_test.cpp; here the wiring is checked through a physical consequence: the
// Hertz contact duration scales as E*^(-2/5) (Johnson 1985, 11.1), so a 32 times stiffer material
// shortens the shortest contact, and with it time.dt = auto, by exactly 4.

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "polydem/error.hpp"
#include "test_scenes.hpp"

namespace polydem {
namespace {

std::vector<std::string> hertz(const std::string& modulus) {
  return {"fill.mass=0.2",
          "particles.contact_law=hertz",
          "walls.contact_law=hertz",
          "particles.youngs_modulus=" + modulus,
          "walls.youngs_modulus=" + modulus,
          "particles.poisson_ratio=0.25",
          "walls.poisson_ratio=0.25"};
}

std::string error_of(const std::vector<std::string>& overrides) {
  try {
    test::design1(overrides);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ContactLawKeys, LinearByDefault) {
  const Scene s = test::design1({"fill.mass=0.2"});
  EXPECT_EQ(s.particle_particle.law, ContactLaw::kLinear);
  EXPECT_EQ(s.particle_wall.law, ContactLaw::kLinear);
}

TEST(ContactLawKeys, HertzReachesBothModels) {
  const Scene s = test::design1(hertz("2e7"));
  EXPECT_EQ(s.particle_particle.law, ContactLaw::kHertzMindlin);
  EXPECT_EQ(s.particle_wall.law, ContactLaw::kHertzMindlin);
  EXPECT_EQ(s.particle_particle.youngs_modulus, 2e7);
  EXPECT_EQ(s.particle_wall.poisson_ratio, 0.25);
  // The particle law alone can change: the walls stay linear.
  const Scene mixed = test::design1({"fill.mass=0.2", "particles.contact_law=hertz"});
  EXPECT_EQ(mixed.particle_particle.law, ContactLaw::kHertzMindlin);
  EXPECT_EQ(mixed.particle_wall.law, ContactLaw::kLinear);
}

TEST(ContactLawKeys, StifferHertzMaterialShortensTheContactAsEToTheMinusTwoFifths) {
  const double soft = shortest_contact(test::design1(hertz("1e7"))).duration;
  const double stiff = shortest_contact(test::design1(hertz("3.2e8"))).duration;
  EXPECT_NEAR(soft / stiff, 4.0, 4.0 * 1e-9);
  // And the law is really the one asked for: the linear law's duration does not depend on E.
  const double linear = shortest_contact(test::design1({"fill.mass=0.2", "particles.youngs_modulus=3.2e8",
                                                        "walls.youngs_modulus=3.2e8"}))
                            .duration;
  const double linear_default = shortest_contact(test::design1({"fill.mass=0.2"})).duration;
  EXPECT_EQ(linear, linear_default);
  EXPECT_NE(linear, soft);
}

TEST(ContactLawKeys, BadValuesNameTheKey) {
  std::string e = error_of({"particles.contact_law=hooke"});
  EXPECT_NE(e.find("particles.contact_law"), std::string::npos) << e;
  EXPECT_NE(e.find("expected linear or hertz"), std::string::npos) << e;
  e = error_of({"walls.youngs_modulus=0"});
  EXPECT_NE(e.find("walls.youngs_modulus"), std::string::npos) << e;
  e = error_of({"particles.poisson_ratio=0.6"});
  EXPECT_NE(e.find("particles.poisson_ratio"), std::string::npos) << e;
  e = error_of({"walls.poisson_ratio=-1"});
  EXPECT_NE(e.find("walls.poisson_ratio"), std::string::npos) << e;
}

}  // namespace
}  // namespace polydem
