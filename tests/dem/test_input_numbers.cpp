// Numerical guards behind the hostile-input rules (issue 23): the adaptive
// quadrature stops on a NaN/inf integrand instead of bisecting it for ever,
// and user numbers are refused by the rule they really break.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "util/params.hpp"
#include "analytic/chute_flow.hpp"
#include "analytic/detail/quadrature.hpp"
#include "util/error.hpp"

using bionicwear::InputError;
namespace detail = bionicwear::analytic::detail;

TEST(InputNumbers, QuadratureStopsAtOnceOnANaNIntegrand) {
  const auto t0 = std::chrono::steady_clock::now();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(detail::integrate_adaptive([&](double) { return nan; }, 0.0, 1.0), std::domain_error);
  EXPECT_THROW(detail::integrate_adaptive([](double x) { return x < 0.7 ? 1.0 : HUGE_VAL; }, 0.0, 1.0),
               std::domain_error);
  // finite integrands are untouched
  EXPECT_NEAR(detail::integrate_adaptive([](double x) { return std::sin(x); }, 0.0, M_PI).value, 2.0, 1e-12);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);
}

TEST(InputNumbers, RobertsChuteRefusesOverflowingInputs) {
  bionicwear::analytic::ChuteFlowInputs in;  // thesis S3 zone 2
  in.entry_speed_m_s = 1e200;
  try {
    bionicwear::analytic::roberts_chute_wear(in);
    FAIL() << "v0 = 1e200 accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("v0 = 1e+200", 0), 0u) << e.what();
  }
}

TEST(InputNumbers, EachTextIsRefusedByTheRuleItBreaks) {
  using bionicwear::parse_number;
  EXPECT_EQ(parse_number("k", "2.5"), 2.5);
  EXPECT_EQ(parse_number("k", "0"), 0.0);
  EXPECT_EQ(parse_number("k", "2.3e-308"), 2.3e-308);
  auto message = [&](const std::string& text) {
    try {
      parse_number("k", text);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  EXPECT_NE(message("1e-320").find("k = '1e-320': is finite but subnormal"), std::string::npos) << message("1e-320");
  EXPECT_NE(message("1e400").find("out of the range of a double"), std::string::npos) << message("1e400");
  EXPECT_NE(message("-1e400").find("out of the range of a double"), std::string::npos) << message("-1e400");
  EXPECT_NE(message("abc").find("k = 'abc': not a finite number"), std::string::npos) << message("abc");
  EXPECT_NE(message("1.5x").find("not a finite number"), std::string::npos) << message("1.5x");
  EXPECT_NE(message("nan").find("not a finite number"), std::string::npos) << message("nan");
  EXPECT_NE(message("inf").find("not a finite number"), std::string::npos) << message("inf");
  EXPECT_NE(message("1e-400").find("underflows to 0"), std::string::npos) << message("1e-400");
}
