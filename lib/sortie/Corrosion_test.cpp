// The corrosion arithmetic against hand computations (day counts written out).
#include <gtest/gtest.h>

#include "sortie/Corrosion.hpp"

using namespace omnindt::sortie;

namespace {
Date d(const char *text) { return parseDate(text).value(); }
}  // namespace

TEST(SortieDate, ParsesFormatsAndCountsDays) {
  EXPECT_EQ(d("1970-01-01").days, 0);
  EXPECT_EQ(d("2000-03-01").days, 11017);
  EXPECT_EQ(toString(d("2024-02-29")), "2024-02-29");
  EXPECT_EQ(toString(d("2026-12-16T11:01:06.123Z")), "2026-12-16");
  EXPECT_EQ(d("2020-06-01").days - d("2016-06-01").days, 4 * 365 + 1);  // 2020-02-29
  EXPECT_FALSE(parseDate("2023-02-29"));
  EXPECT_FALSE(parseDate("2023-13-01"));
  EXPECT_FALSE(parseDate("23-01-01"));
  EXPECT_FALSE(parseDate("2023/01/01"));
  EXPECT_DOUBLE_EQ(yearsBetween(d("2020-01-01"), d("2021-01-01")), 366.0 / 365.25);
  EXPECT_EQ(toString(addYears(d("2026-06-01"), 0.5)), "2026-11-30");  // 182.625 days -> 182
}

TEST(SortieCorrosion, RatesRemainingLifeAndNextInspectionByHand) {
  // Installed 2012-06-01 at 9.5 mm; 2016-06-01 9.0; 2020-06-01 8.4; survey 2026-06-01 at 7.45,
  // t_required 7.0 (the example plan's W-02 and its true thickness).
  // initial -> survey: 14 * 365 + 3 leap days (2016, 2020, 2024) = 5113 d = 13.998631 y
  // previous -> survey: 6 * 365 + 1 (2024) = 2191 d = 5.998631 y
  const double lt = (9.5 - 7.45) / (5113.0 / 365.25);  // 0.146443 mm/y
  const double st = (8.4 - 7.45) / (2191.0 / 365.25);  // 0.158369 mm/y
  const double rl = (7.45 - 7.0) / st;                 // 2.841457 y
  EXPECT_NEAR(lt, 0.146443, 1e-6);
  EXPECT_NEAR(st, 0.158369, 1e-6);
  EXPECT_NEAR(rl, 2.841457, 1e-6);

  const auto a = assess(7.45, d("2026-06-01"), 7.0,
                        {{d("2020-06-01"), 8.4}, {d("2012-06-01"), 9.5}, {d("2016-06-01"), 9.0}}, 10.0);
  ASSERT_TRUE(a) << a.error();
  EXPECT_NEAR(*a.value().long_term_rate_mm_year, lt, 1e-12);
  EXPECT_NEAR(*a.value().short_term_rate_mm_year, st, 1e-12);
  EXPECT_NEAR(*a.value().governing_rate_mm_year, st, 1e-12);  // the short-term rate governs
  EXPECT_NEAR(*a.value().remaining_life_years, rl, 1e-9);
  EXPECT_FALSE(a.value().below_required);
  // Half the remaining life: 1.420735 y = 518.9 days -> 518 days after 2026-06-01.
  EXPECT_EQ(toString(a.value().next_inspection), "2027-11-01");
  EXPECT_EQ(a.value().next_inspection.days - d("2026-06-01").days, 518);
}

TEST(SortieCorrosion, LongTermGovernsWhenFaster) {
  // 2010-01-01 10.0 -> 2020-01-01 9.0 (3652 d) -> survey 2021-01-01 8.98 (366 d).
  const auto a = assess(8.98, d("2021-01-01"), 6.0, {{d("2010-01-01"), 10.0}, {d("2020-01-01"), 9.0}}, 10.0).value();
  const double lt = 1.02 / (4018.0 / 365.25);  // 0.092720
  const double st = 0.02 / (366.0 / 365.25);   // 0.019959
  EXPECT_NEAR(*a.long_term_rate_mm_year, lt, 1e-12);
  EXPECT_NEAR(*a.short_term_rate_mm_year, st, 1e-12);
  EXPECT_NEAR(*a.governing_rate_mm_year, lt, 1e-12);
  EXPECT_NEAR(*a.remaining_life_years, 2.98 / lt, 1e-9);  // 32.14 y: half is beyond the 10-year cap
  EXPECT_EQ(toString(a.next_inspection), "2031-01-01");  // 3652.5 d -> 3652 d (2 leap days)
}

TEST(SortieCorrosion, BelowRequiredIsDueNow) {
  const auto a = assess(9.2, d("2026-12-16"), 9.5, {{d("2020-06-01"), 10.9}}, 10.0).value();
  EXPECT_TRUE(a.below_required);
  EXPECT_DOUBLE_EQ(*a.remaining_life_years, 0.0);
  EXPECT_EQ(a.next_inspection, d("2026-12-16"));
  // Without history too.
  const auto b = assess(9.2, d("2026-12-16"), 9.5, {}, 10.0).value();
  EXPECT_TRUE(b.below_required);
  EXPECT_DOUBLE_EQ(*b.remaining_life_years, 0.0);
  EXPECT_FALSE(b.long_term_rate_mm_year.has_value());
}

TEST(SortieCorrosion, NoLossIsUnboundedAndNoHistoryHasNoRate) {
  const auto grow = assess(12.8, d("2026-01-01"), 9.5, {{d("2020-01-01"), 12.7}}, 10.0).value();
  EXPECT_LT(*grow.governing_rate_mm_year, 0.0);
  EXPECT_FALSE(grow.remaining_life_years.has_value());
  EXPECT_TRUE(grow.unbounded_life);
  EXPECT_EQ(toString(grow.next_inspection), "2036-01-01");  // the 10-year cap (3652 d)
  const auto none = assess(12.0, d("2026-01-01"), 9.5, {}, 10.0).value();
  EXPECT_FALSE(none.long_term_rate_mm_year.has_value());
  EXPECT_FALSE(none.remaining_life_years.has_value());
  EXPECT_FALSE(none.unbounded_life);
}

TEST(SortieCorrosion, RefusesReadingsNotBeforeTheSurvey) {
  EXPECT_FALSE(assess(9.0, d("2020-01-01"), 7.0, {{d("2020-01-01"), 9.5}}, 10.0));
  EXPECT_FALSE(assess(9.0, d("2020-01-01"), 7.0, {{d("2021-01-01"), 9.5}}, 10.0));
  EXPECT_FALSE(corrosionRate({d("2021-01-01"), 9.5}, {d("2020-01-01"), 9.0}));
  EXPECT_DOUBLE_EQ(remainingLife(9.0, 7.0, 0.5).value(), 4.0);
  EXPECT_FALSE(remainingLife(9.0, 7.0, 0.0).has_value());
  EXPECT_DOUBLE_EQ(remainingLife(7.0, 7.0, 0.5).value(), 0.0);
}
