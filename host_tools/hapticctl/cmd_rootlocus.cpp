// hapticctl rootlocus: the root loci of the section 4.3 admittances (Fig. 4-8, 4-10, 4-12): the
// poles of Y(s) = x_r' / F_h as one gain sweeps, from the denominators printed in the dissertation.
//   hapticctl rootlocus --model 4.19|4.20|4.24 [--gain kr|kv] [--from G --to G --points N]
//                       [--mh --bh --mr --br --kr --kv --bv] [--csv FILE] [--json]
// Exit code: 0 done, 2 usage.
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace hapticctl {

namespace {

struct Params {
  double mh = 0.0215, bh = 1.5, mr = 0.35, br = 51.0, kr = 8000.0, kv = 1000.0, bv = 10.0;
};

// Denominators, highest power first.
// (4.19) (Mr + Mh) s^2 + (Br + Bh) s + Kr: the ideal interface, perfect tracking.
// (4.20) D2 = Mh Mr s^4 + (Mr Bh + Mh Br) s^3 + {Kv (Mh + Mr) + Bh Br + Mh Kv} s^2
//            + {Kv Br + Bh (Kv + Kr)} s + Kv Kr: the physically connected interface.
// (4.24) D4 = Mh Mr s^4 + {Mr (Bh + Bv) + Mh (Br + Bv)} s^3 + {Mh (Kr + Kv) + Kv Mr + Br Bv + Br Bh
//            + Bh Bv} s^2 + {Kv (Bh + Br) + Kr Bv + Bh Kr} s + Kr Kv: the electromagnetic interface.
std::vector<double> denominator(const std::string& model, const Params& p) {
  if (model == "4.19") return {p.mr + p.mh, p.br + p.bh, p.kr};
  if (model == "4.20")
    return {p.mh * p.mr, p.mr * p.bh + p.mh * p.br, p.kv * (p.mh + p.mr) + p.bh * p.br + p.mh * p.kv,
            p.kv * p.br + p.bh * (p.kv + p.kr), p.kv * p.kr};
  return {p.mh * p.mr, p.mr * (p.bh + p.bv) + p.mh * (p.br + p.bv),
          p.mh * (p.kr + p.kv) + p.kv * p.mr + p.br * p.bv + p.br * p.bh + p.bh * p.bv,
          p.kv * (p.bh + p.br) + p.kr * p.bv + p.bh * p.kr, p.kr * p.kv};
}

// Numerators: (4.19) s; (4.20) Kv s; (4.24) (Bv s + Kv) s.
std::vector<double> numerator(const std::string& model, const Params& p) {
  if (model == "4.19") return {1.0, 0.0};
  if (model == "4.20") return {p.kv, 0.0};
  return {p.bv, p.kv, 0.0};
}

// Roots of a polynomial (highest power first) as the eigenvalues of its companion matrix.
std::vector<std::complex<double>> roots(std::vector<double> c) {
  while (c.size() > 1 && c.front() == 0.0) c.erase(c.begin());
  const int n = static_cast<int>(c.size()) - 1;
  std::vector<std::complex<double>> r;
  if (n < 1) return r;
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(n, n);
  for (int j = 0; j < n; ++j) m(0, j) = -c[static_cast<std::size_t>(j + 1)] / c[0];
  for (int i = 1; i < n; ++i) m(i, i - 1) = 1.0;
  Eigen::EigenSolver<Eigen::MatrixXd> es(m, false);
  for (int i = 0; i < n; ++i) r.push_back(es.eigenvalues()(i));
  // Sorted by imaginary then real part: a stable order for the branches of a printed locus.
  std::sort(r.begin(), r.end(), [](auto a, auto b) { return a.imag() != b.imag() ? a.imag() < b.imag() : a.real() < b.real(); });
  return r;
}

void usage(std::FILE* out) {
  std::fprintf(out,
               "usage: hapticctl rootlocus --model 4.19|4.20|4.24 [--gain kr|kv] [--from G] [--to G] [--points N]\n"
               "       [--mh KG] [--bh NSPM] [--mr KG] [--br NSPM] [--kr NPM] [--kv NPM] [--bv NSPM] [--csv FILE] [--json]\n"
               "  the poles of the section 4.3 admittance as the gain sweeps (log-spaced); defaults: the sim's\n"
               "  finger (0.0215 kg, 1.5 N s/m) and exoskeleton at the coil radius (0.35 kg, 51 N s/m, 8000 N/m),\n"
               "  Kv 1000 N/m, Bv 10 N s/m, gain kr from 1 to 1e6\n");
}

}  // namespace

int cmd_rootlocus(int argc, char** argv) {
  Params p;
  std::string model, gain = "kr", csv;
  double from = 1.0, to = 1e6;
  int points = 200;
  bool json = false;
  for (int i = 1; i < argc; ++i) {
    const char* a = argv[i];
    const auto num = [&](double& out) {
      if (i + 1 >= argc) return false;
      char* end = nullptr;
      out = std::strtod(argv[++i], &end);
      return end && *end == '\0' && std::isfinite(out);
    };
    double v = 0;
    bool ok = true;
    if (!std::strcmp(a, "--model") && i + 1 < argc) model = argv[++i];
    else if (!std::strcmp(a, "--gain") && i + 1 < argc) gain = argv[++i];
    else if (!std::strcmp(a, "--csv") && i + 1 < argc) csv = argv[++i];
    else if (!std::strcmp(a, "--json")) json = true;
    else if (!std::strcmp(a, "--from")) ok = num(from);
    else if (!std::strcmp(a, "--to")) ok = num(to);
    else if (!std::strcmp(a, "--points")) ok = num(v) && v >= 2 && v <= 100000 && ((points = static_cast<int>(v)), true);
    else if (!std::strcmp(a, "--mh")) ok = num(p.mh);
    else if (!std::strcmp(a, "--bh")) ok = num(p.bh);
    else if (!std::strcmp(a, "--mr")) ok = num(p.mr);
    else if (!std::strcmp(a, "--br")) ok = num(p.br);
    else if (!std::strcmp(a, "--kr")) ok = num(p.kr);
    else if (!std::strcmp(a, "--kv")) ok = num(p.kv);
    else if (!std::strcmp(a, "--bv")) ok = num(p.bv);
    else {
      std::fprintf(stderr, "hapticctl rootlocus: unknown option %s\n", a);
      usage(stderr);
      return 2;
    }
    if (!ok) {
      std::fprintf(stderr, "hapticctl rootlocus: %s needs a number\n", a);
      return 2;
    }
  }
  if (model != "4.19" && model != "4.20" && model != "4.24") {
    std::fprintf(stderr, "hapticctl rootlocus: --model must be 4.19, 4.20 or 4.24\n");
    usage(stderr);
    return 2;
  }
  if ((gain != "kr" && gain != "kv") || !(from > 0 && to > from) || p.mh <= 0 || p.mr <= 0 || p.bh < 0 || p.br < 0 ||
      p.bv < 0 || p.kr < 0 || p.kv < 0) {
    std::fprintf(stderr, "hapticctl rootlocus: --gain kr|kv, 0 < --from < --to, masses > 0, the rest >= 0\n");
    return 2;
  }
  std::FILE* f = nullptr;
  if (!csv.empty() && !(f = std::fopen(csv.c_str(), "w"))) {
    std::fprintf(stderr, "hapticctl rootlocus: cannot write %s\n", csv.c_str());
    return 1;
  }
  const int order = static_cast<int>(denominator(model, p).size()) - 1;
  if (f) {
    std::fprintf(f, "gain_%s", gain == "kr" ? "kr_npm" : "kv_npm");
    for (int k = 1; k <= order; ++k) std::fprintf(f, ",pole%d_re_radps,pole%d_im_radps", k, k);
    std::fprintf(f, "\n");
  }
  double max_re = -INFINITY, critical = NAN;
  for (int i = 0; i < points; ++i) {
    Params q = p;
    const double g = from * std::pow(to / from, static_cast<double>(i) / (points - 1));
    (gain == "kr" ? q.kr : q.kv) = g;
    const auto r = roots(denominator(model, q));
    if (f) std::fprintf(f, "%.9g", g);
    for (const auto& z : r) {
      if (f) std::fprintf(f, ",%.9g,%.9g", z.real(), z.imag());
      max_re = std::max(max_re, z.real());
      if (z.real() > 0 && std::isnan(critical)) critical = g;
    }
    if (f) std::fprintf(f, "\n");
  }
  if (f) std::fclose(f);
  const auto zeros = roots(numerator(model, p));
  if (json) {
    std::printf("{\"model\": \"%s\", \"gain\": \"%s\", \"from\": %.6g, \"to\": %.6g, \"points\": %d, \"order\": %d, "
                "\"max_real_radps\": %.9g, \"critical_gain\": %s, \"zeros\": [",
                model.c_str(), gain.c_str(), from, to, points, order, max_re,
                std::isnan(critical) ? "null" : std::to_string(critical).c_str());
    for (std::size_t k = 0; k < zeros.size(); ++k)
      std::printf("%s[%.9g, %.9g]", k ? ", " : "", zeros[k].real(), zeros[k].imag());
    std::printf("]}\n");
  } else {
    std::printf("eq. %s, %d poles, %s from %g to %g (%d points): largest real part %.6g rad/s%s\n", model.c_str(), order,
                gain.c_str(), from, to, points, max_re, std::isnan(critical) ? "; stable throughout" : "");
    if (!std::isnan(critical)) std::printf("  first unstable at %s = %.6g\n", gain.c_str(), critical);
  }
  return 0;
}

}  // namespace hapticctl
