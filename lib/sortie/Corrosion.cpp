#include "sortie/Corrosion.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace omnindt::sortie {

namespace {
constexpr double kDaysPerYear = 365.25;

// Howard Hinnant's days_from_civil / civil_from_days.
int64_t daysFromCivil(int64_t y, unsigned m, unsigned d) {
  y -= m <= 2;
  const int64_t era = (y >= 0 ? y : y - 399) / 400;
  const auto yoe = static_cast<unsigned>(y - era * 400);
  const unsigned doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + static_cast<int64_t>(doe) - 719468;
}

void civilFromDays(int64_t z, int64_t &y, unsigned &m, unsigned &d) {
  z += 719468;
  const int64_t era = (z >= 0 ? z : z - 146096) / 146097;
  const auto doe = static_cast<unsigned>(z - era * 146097);
  const unsigned yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  y = static_cast<int64_t>(yoe) + era * 400;
  const unsigned doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const unsigned mp = (5 * doy + 2) / 153;
  d = doy - (153 * mp + 2) / 5 + 1;
  m = mp < 10 ? mp + 3 : mp - 9;
  y += m <= 2;
}

bool leap(int64_t y) { return (y % 4 == 0 && y % 100 != 0) || y % 400 == 0; }
}  // namespace

Date dateFromCivil(int year, unsigned month, unsigned day) { return Date{daysFromCivil(year, month, day)}; }

Expected<Date> parseDate(const std::string &text) {
  const auto bad = [&] { return Expected<Date>::failure("'" + text + "' is not a date (YYYY-MM-DD)"); };
  if (text.size() < 10 || (text.size() > 10 && text[10] != 'T' && text[10] != ' ')) return bad();
  for (size_t i = 0; i < 10; ++i) {
    const bool dash = i == 4 || i == 7;
    if (dash ? text[i] != '-' : !std::isdigit(static_cast<unsigned char>(text[i]))) return bad();
  }
  const int y = std::stoi(text.substr(0, 4));
  const auto m = static_cast<unsigned>(std::stoi(text.substr(5, 2)));
  const auto d = static_cast<unsigned>(std::stoi(text.substr(8, 2)));
  static constexpr unsigned kDays[] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  if (m < 1 || m > 12 || d < 1 || d > kDays[m - 1] + (m == 2 && leap(y) ? 1u : 0u)) return bad();
  return dateFromCivil(y, m, d);
}

std::string toString(const Date &date) {
  int64_t y = 0;
  unsigned m = 0, d = 0;
  civilFromDays(date.days, y, m, d);
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%04lld-%02u-%02u", static_cast<long long>(y), m, d);
  return buf;
}

double yearsBetween(const Date &from, const Date &to) { return static_cast<double>(to.days - from.days) / kDaysPerYear; }

Date addYears(const Date &from, double years) {
  return Date{from.days + static_cast<int64_t>(std::floor(years * kDaysPerYear))};
}

Expected<double> corrosionRate(const Reading &earlier, const Reading &later) {
  if (!(earlier.date < later.date)) {
    return Expected<double>::failure("reading of " + toString(later.date) + " is not after " + toString(earlier.date));
  }
  return (earlier.thickness_mm - later.thickness_mm) / yearsBetween(earlier.date, later.date);
}

std::optional<double> remainingLife(double t_actual_mm, double t_required_mm, double rate) {
  if (t_actual_mm <= t_required_mm) return 0.0;
  if (!(rate > 0.0)) return std::nullopt;
  return (t_actual_mm - t_required_mm) / rate;
}

Date nextInspection(const Date &survey, std::optional<double> remaining_life_years, double max_interval_years) {
  const double interval = remaining_life_years ? std::min(0.5 * *remaining_life_years, max_interval_years) : max_interval_years;
  return addYears(survey, interval);
}

Expected<Assessment> assess(double t_actual_mm, const Date &survey, double t_required_mm, std::vector<Reading> readings,
                            double max_interval_years) {
  Assessment a;
  a.below_required = t_actual_mm < t_required_mm;
  std::sort(readings.begin(), readings.end(), [](const Reading &x, const Reading &y) { return x.date < y.date; });
  const Reading actual{survey, t_actual_mm};
  if (!readings.empty()) {
    const Expected<double> lt = corrosionRate(readings.front(), actual);
    const Expected<double> st = corrosionRate(readings.back(), actual);
    if (!lt) return Expected<Assessment>::failure(lt.error());
    if (!st) return Expected<Assessment>::failure(st.error());
    a.long_term_rate_mm_year = lt.value();
    a.short_term_rate_mm_year = st.value();
    a.governing_rate_mm_year = std::max(lt.value(), st.value());
    a.remaining_life_years = remainingLife(t_actual_mm, t_required_mm, *a.governing_rate_mm_year);
    a.unbounded_life = !a.remaining_life_years.has_value();
  } else if (a.below_required || t_actual_mm == t_required_mm) {
    a.remaining_life_years = 0.0;
  }
  if (a.remaining_life_years && *a.remaining_life_years == 0.0) {
    a.next_inspection = survey;
  } else {
    a.next_inspection = nextInspection(survey, a.remaining_life_years, max_interval_years);
  }
  return a;
}

}  // namespace omnindt::sortie
