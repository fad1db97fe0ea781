#pragma once
// Corrosion arithmetic of condition-monitoring locations, API 570 / 510 style, as pure functions.
//
//   long-term rate   LT = (t_initial  − t_actual) / years(initial → actual)        [mm/year]
//   short-term rate  ST = (t_previous − t_actual) / years(previous → actual)
//   remaining life   RL = (t_actual − t_required) / max(LT, ST)                    [years]
//   next inspection  at most RL / 2 from the survey, and at most the plan's maximum interval
//
// t_initial is the earliest reading at the point (or the nominal thickness at the installation
// date, when the plan gives one); t_previous is the latest reading before this survey. With one
// earlier reading LT = ST. No earlier reading: no rate, no remaining life (the point is judged
// against t_required only). A rate ≤ 0 (no measurable loss) gives an unbounded remaining life
// and the maximum interval. At or below t_required the remaining life is 0 and the next
// inspection is the survey date itself (the point is already due).
// Years are days / 365.25.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "util/Expected.hpp"

namespace omnindt::sortie {

// A calendar date as days since 1970-01-01 (proleptic Gregorian).
struct Date {
  int64_t days{0};
  bool operator==(const Date &o) const { return days == o.days; }
  bool operator<(const Date &o) const { return days < o.days; }
};
// "YYYY-MM-DD" (also the date part of an ISO 8601 time "YYYY-MM-DDT..."); refused otherwise.
Expected<Date> parseDate(const std::string &text);
std::string toString(const Date &date);  // "YYYY-MM-DD"
Date dateFromCivil(int year, unsigned month, unsigned day);
double yearsBetween(const Date &from, const Date &to);
Date addYears(const Date &from, double years);  // rounded down to whole days

struct Reading {
  Date date;
  double thickness_mm{0.0};
};

// (t_earlier − t_later) / years; refused when the later date is not after the earlier one.
Expected<double> corrosionRate(const Reading &earlier, const Reading &later);
// (t_actual − t_required) / rate; 0 at or below t_required; nullopt (unbounded) for rate ≤ 0.
std::optional<double> remainingLife(double t_actual_mm, double t_required_mm, double rate);
// The survey date plus min(RL / 2, maxInterval); RL unbounded: maxInterval.
Date nextInspection(const Date &survey, std::optional<double> remaining_life_years, double max_interval_years);

struct Assessment {
  std::optional<double> long_term_rate_mm_year;   // mm/year
  std::optional<double> short_term_rate_mm_year;  // mm/year
  std::optional<double> governing_rate_mm_year;   // max(LT, ST)
  std::optional<double> remaining_life_years;     // years; nullopt: no rate, or no measurable loss
  bool unbounded_life{false};                     // a rate exists and is ≤ 0
  Date next_inspection;
  bool below_required{false};
};

// The whole assessment of one point read `t_actual_mm` on `survey`, from its earlier `readings`
// (any order; readings on or after the survey date are refused).
Expected<Assessment> assess(double t_actual_mm, const Date &survey, double t_required_mm, std::vector<Reading> readings,
                            double max_interval_years);

}  // namespace omnindt::sortie
