#include "experiment/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>

#include "aam/image.hpp"
#include "eval/metrics.hpp"

namespace mp::experiment {
namespace {

const char* const kColours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#7f7f7f", "#bcbd22",
                                "#9467bd", "#8c564b", "#17becf", "#d62728", "#e377c2"};

std::string fmt(double v, int digits = 3) {
    if (!std::isfinite(v)) return "&ndash;";
    char b[32];
    std::snprintf(b, sizeof b, "%.*f", digits, v);
    return b;
}

std::string escape(const std::string& s) {
    std::string o;
    for (char c : s) {
        if (c == '<') o += "&lt;";
        else if (c == '>') o += "&gt;";
        else if (c == '&') o += "&amp;";
        else if (c == '"') o += "&quot;";
        else o += c;
    }
    return o;
}

std::string colourOf(const ProtocolConfig& config, const std::string& method) {
    const auto it = std::find(config.methods.begin(), config.methods.end(), method);
    return kColours[size_t(it - config.methods.begin()) % (sizeof kColours / sizeof *kColours)];
}

double stat(const Json& summary, const std::string& method, const std::string& metric, const char* what) {
    return numberOf(summary.at("methods").at(method).at(metric).at(what));
}

// A bar per method: mean over runs, whisker +- one standard deviation (Fig. 3).
std::string barChart(const ReportInputs& in, const std::string& metric, const std::string& title) {
    const int w = 420, h = 260, left = 50, bottom = 70, top = 30;
    const auto& methods = in.config.methods;
    double ymax = 0;
    for (const auto& m : methods) {
        const double mean = stat(in.summary, m, metric, "mean"), sd = stat(in.summary, m, metric, "std");
        if (std::isfinite(mean)) ymax = std::max(ymax, mean + (std::isfinite(sd) ? sd : 0));
    }
    if (ymax <= 0) ymax = 1;
    ymax *= 1.1;
    const double plotH = h - top - bottom, slot = double(w - left - 10) / double(methods.size());
    auto y = [&](double v) { return top + plotH * (1 - std::max(0.0, v) / ymax); };
    std::string s = "<svg xmlns='http://www.w3.org/2000/svg' width='" + std::to_string(w) + "' height='" +
                    std::to_string(h) + "' font-family='sans-serif' font-size='11'>";
    s += "<text x='" + std::to_string(w / 2) + "' y='16' text-anchor='middle' font-size='13'>" + escape(title) +
         "</text>";
    for (int k = 0; k <= 4; ++k) {
        const double v = ymax * k / 4;
        s += "<line x1='" + std::to_string(left) + "' x2='" + std::to_string(w - 10) + "' y1='" + fmt(y(v), 1) +
             "' y2='" + fmt(y(v), 1) + "' stroke='#ddd'/>";
        s += "<text x='" + std::to_string(left - 4) + "' y='" + fmt(y(v) + 4, 1) + "' text-anchor='end'>" +
             fmt(v, ymax < 1 ? 3 : 2) + "</text>";
    }
    for (size_t i = 0; i < methods.size(); ++i) {
        const double mean = stat(in.summary, methods[i], metric, "mean"), sd = stat(in.summary, methods[i], metric, "std");
        const double x0 = left + slot * double(i) + slot * 0.15, bw = slot * 0.7, cx = x0 + bw / 2;
        if (std::isfinite(mean)) {
            s += "<rect x='" + fmt(x0, 1) + "' y='" + fmt(y(mean), 1) + "' width='" + fmt(bw, 1) + "' height='" +
                 fmt(y(0) - y(mean), 1) + "' fill='" + colourOf(in.config, methods[i]) + "'><title>" +
                 escape(methods[i]) + ": " + fmt(mean, 4) + " &#177; " + fmt(sd, 4) + "</title></rect>";
            if (std::isfinite(sd))
                s += "<path d='M" + fmt(cx, 1) + " " + fmt(y(mean - sd), 1) + "V" + fmt(y(mean + sd), 1) + "M" +
                     fmt(cx - 5, 1) + " " + fmt(y(mean + sd), 1) + "h10M" + fmt(cx - 5, 1) + " " +
                     fmt(y(mean - sd), 1) + "h10' stroke='black'/>";
        }
        s += "<text transform='translate(" + fmt(cx + 4, 1) + "," + std::to_string(h - bottom + 8) +
             ") rotate(45)'>" + escape(methods[i]) + "</text>";
    }
    s += "<line x1='" + std::to_string(left) + "' x2='" + std::to_string(w - 10) + "' y1='" + fmt(y(0), 1) +
         "' y2='" + fmt(y(0), 1) + "' stroke='black'/></svg>";
    return s;
}

// Mouth opening per frame (NaN at unusable frames of the truth).
Eigen::VectorXd predictedOpening(const aam::AamModel& aam, const Eigen::MatrixXd& params) {
    Eigen::MatrixXd lm(params.rows(), 136);
    for (Eigen::Index t = 0; t < params.rows(); ++t)
        lm.row(t) = aam.shapeFromParams(Eigen::VectorXf(params.row(t).transpose().cast<float>())).cast<double>().transpose();
    return eval::mouthOpening(lm);
}

// An SVG path through the finite values, broken where they are not.
std::string polyline(const Eigen::VectorXd& v, double x0, double dx, const std::function<double(double)>& y,
                     const std::string& colour, double width, bool dashed = false) {
    std::string s, d;
    auto flush = [&] {
        if (!d.empty())
            s += "<path d='" + d + "' fill='none' stroke='" + colour + "' stroke-width='" + fmt(width, 1) + "'" +
                 (dashed ? " stroke-dasharray='4 3'" : "") + "/>";
        d.clear();
    };
    for (Eigen::Index t = 0; t < v.size(); ++t) {
        if (!std::isfinite(v[t])) {
            flush();
            continue;
        }
        d += (d.empty() ? "M" : "L") + fmt(x0 + dx * double(t), 1) + " " + fmt(y(v[t]), 1);
    }
    flush();
    return s;
}

// Truth and one method's mouth opening over the example sentence (Figs. 5-7).
std::string trajectoryChart(const Eigen::VectorXd& truth, const Eigen::VectorXd& truthAam, const Eigen::VectorXd& pred,
                            const std::string& title, const std::string& colour, double lo, double hi) {
    const int w = 620, h = 200, left = 50, right = 10, top = 24, bottom = 30;
    const double dx = double(w - left - right) / double(std::max<Eigen::Index>(1, truth.size() - 1));
    auto y = [&](double v) { return top + (h - top - bottom) * (1 - (v - lo) / (hi - lo)); };
    std::string s = "<svg xmlns='http://www.w3.org/2000/svg' width='" + std::to_string(w) + "' height='" +
                    std::to_string(h) + "' font-family='sans-serif' font-size='11'>";
    s += "<text x='" + std::to_string(left) + "' y='14' font-size='13'>" + escape(title) + "</text>";
    for (int k = 0; k <= 4; ++k) {
        const double v = lo + (hi - lo) * k / 4;
        s += "<line x1='" + std::to_string(left) + "' x2='" + std::to_string(w - right) + "' y1='" + fmt(y(v), 1) +
             "' y2='" + fmt(y(v), 1) + "' stroke='#eee'/><text x='" + std::to_string(left - 4) + "' y='" +
             fmt(y(v) + 4, 1) + "' text-anchor='end'>" + fmt(v, 2) + "</text>";
    }
    for (int sec = 0; double(sec) * 25 < double(truth.size()); ++sec)
        s += "<text x='" + fmt(left + dx * sec * 25, 1) + "' y='" + std::to_string(h - 12) + "' text-anchor='middle'>" +
             std::to_string(sec) + " s</text>";
    s += polyline(truthAam, left, dx, y, "#999", 1.5, true) + polyline(truth, left, dx, y, "black", 2) +
         polyline(pred, left, dx, y, colour, 2);
    s += "<text x='" + std::to_string(w - right - 330) + "' y='14'><tspan fill='black'>&#9473; tracked</tspan> "
         "<tspan fill='#999'>- - AAM reconstruction of the tracked face</tspan> <tspan fill='" + colour +
         "'>&#9473; predicted</tspan></text></svg>";
    return s;
}

// The lower face of the AAM's frame (jaw width, nose to chin, with a margin),
// where the articulation is.
struct Box {
    int x, y, w, h;
};
Box lowerFaceBox(const aam::AamModel& aam) {
    const aam::Shape& s = aam.meanShape();
    auto x = [&](int p) { return s[2 * p]; };
    auto y = [&](int p) { return s[2 * p + 1]; };
    const float x0 = x(3), x1 = x(13), y0 = y(29), y1 = y(8);  // jaw sides, nose bridge, chin
    const float mx = 0.1f * (x1 - x0), my = 0.1f * (y1 - y0);
    return {int(x0 - mx), int(y0 - my), int(x1 - x0 + 2 * mx), int(y1 - y0 + 2 * my)};
}

std::string pngUri(const aam::Image& img) { return "data:image/png;base64," + base64(aam::encodePng(img)); }

std::string framesRow(const aam::AamModel& aam, const Eigen::MatrixXd& params, const std::vector<Eigen::Index>& frames) {
    const Box b = lowerFaceBox(aam);
    std::vector<aam::Image> tiles;
    for (Eigen::Index t : frames)
        tiles.push_back(aam::crop(aam.render(Eigen::VectorXf(params.row(t).transpose().cast<float>())), b.x, b.y, b.w, b.h));
    return pngUri(aam::tile(tiles, int(tiles.size())));
}

std::string scoresTable(const std::vector<std::pair<std::string, Scores>>& rows) {
    std::string s = "<table><tr><th>method</th><th>rms_aam</th><th>lmd_px</th><th>mouth_corr</th><th>rms_delta</th></tr>";
    for (const auto& [name, sc] : rows)
        s += "<tr><td>" + escape(name) + "</td><td>" + fmt(sc.rmsAam) + "</td><td>" + fmt(sc.lmdPx, 2) + "</td><td>" +
             fmt(sc.mouthCorr) + "</td><td>" + fmt(sc.rmsDelta) + "</td></tr>";
    return s + "</table>";
}

std::string summaryTable(const ReportInputs& in) {
    std::string s = "<table><tr><th>method</th>";
    for (const auto& m : protocolMetricNames()) s += "<th>" + m + "</th>";
    s += "<th>runs</th></tr>";
    for (const auto& m : in.config.methods) {
        s += "<tr><td><span class='sw' style='background:" + colourOf(in.config, m) + "'></span>" + escape(m) + "</td>";
        for (const auto& metric : protocolMetricNames())
            s += "<td>" + fmt(stat(in.summary, m, metric, "mean"), metric == "lmd_px" ? 2 : 3) + " &#177; " +
                 fmt(stat(in.summary, m, metric, "std"), metric == "lmd_px" ? 2 : 3) + "</td>";
        s += "<td>" + std::to_string(int(stat(in.summary, m, "rms_aam", "n"))) + "</td></tr>";
    }
    return s + "</table>";
}

std::string testsTable(const Json& tests) {
    std::string s = "<table><tr><th>pair</th>";
    for (const auto& m : protocolMetricNames()) s += "<th>" + m + ": mean diff, p(t), p(Wilcoxon)</th>";
    s += "</tr>";
    for (const auto& [pair, perMetric] : tests.items()) {
        s += "<tr><td>" + escape(pair) + "</td>";
        for (const auto& m : protocolMetricNames()) {
            const Json& t = perMetric.at(m);
            s += "<td>" + fmt(numberOf(t.at("mean_difference")), 4) + ", " + fmt(numberOf(t.at("t_test_p")), 4) + ", " +
                 fmt(numberOf(t.at("wilcoxon_p")), 4) + "</td>";
        }
        s += "</tr>";
    }
    return s + "</table>";
}

std::string perRunTable(const ReportInputs& in) {
    std::string s = "<table><tr><th>run</th><th>seed</th>";
    for (const auto& m : in.config.methods) s += "<th>" + escape(m) + "</th>";
    s += "<th>settings chosen on validation / training</th></tr>";
    for (const auto& r : in.runs) {
        s += "<tr><td>" + std::to_string(r.split.index) + "</td><td>" + std::to_string(r.split.seed) + "</td>";
        for (const auto& m : in.config.methods) {
            const Scores* sc = r.find(m);
            s += "<td>" + (sc ? fmt(sc->rmsAam) : std::string("&ndash;")) + "</td>";
        }
        std::string notes;
        for (const auto& [k, v] : r.notes) notes += (notes.empty() ? "" : "; ") + k + ": " + v;
        s += "<td class='small'>" + escape(notes) + "</td></tr>";
    }
    return s + "</table>";
}

// Figures of the example sentence of the first finished run.
std::string exampleSection(const ReportInputs& in) {
    const RunResult& r = in.runs.front();
    const io::CorpusClip* clip = in.corpus.find(r.exampleClip);
    if (!clip) return "<p>The example clip " + escape(r.exampleClip) + " is not in the corpus.</p>";
    const Eigen::MatrixXd truthLm = clip->landmarks.cast<double>();
    Eigen::VectorXd truth = eval::mouthOpening(truthLm);
    for (Eigen::Index t = 0; t < truth.size(); ++t)
        if (!clip->usable[size_t(t)]) truth[t] = std::nan("");
    std::map<std::string, Eigen::VectorXd> openings;
    double lo = 1e9, hi = -1e9;
    auto range = [&](const Eigen::VectorXd& v) {
        for (Eigen::Index t = 0; t < v.size(); ++t)
            if (std::isfinite(v[t])) lo = std::min(lo, v[t]), hi = std::max(hi, v[t]);
    };
    const Eigen::VectorXd truthAam = predictedOpening(in.aam, clip->aam.cast<double>());
    range(truth);
    for (const auto& [m, p] : r.examplePredictions) range(openings[m] = predictedOpening(in.aam, p));
    const double pad = 0.05 * (hi - lo + 1e-9);
    lo -= pad, hi += pad;

    std::string s = "<h2>One test sentence: " + escape(r.exampleClip) + " (run " + std::to_string(r.split.index) +
                    ")</h2><h3>Mouth trajectories (the paper's Figs. 5&ndash;7)</h3><p>Mouth opening (inner-lip gap "
                    "over the inter-ocular distance) of the landmarks reconstructed from each method's predicted AAM "
                    "parameters, against the opening of the tracked landmarks (black; gaps are frames without a "
                    "usable face). Dashed: the same from the AAM parameters of the tracked face, the best any method "
                    "predicting AAM parameters can do.</p>";
    for (const char* m : {"voice-puppetry", "sgplvm-a", "sgplvm-b", "sgplvm-bc", "ridge", "tcn"})
        if (openings.count(m))
            s += "<div>" + trajectoryChart(truth, truthAam, openings[m], m, colourOf(in.config, m), lo, hi) + "</div>";

    std::vector<Eigen::Index> usable;
    for (Eigen::Index t = 0; t < clip->frames(); ++t)
        if (clip->usable[size_t(t)]) usable.push_back(t);
    std::vector<Eigen::Index> frames;
    const int count = 8;
    for (int k = 0; k < count && !usable.empty(); ++k)
        frames.push_back(usable[size_t((0.1 + 0.8 * k / (count - 1)) * double(usable.size() - 1))]);
    s += "<h3>Rendered frames (the paper's Fig. 4)</h3><p>Frames ";
    for (size_t k = 0; k < frames.size(); ++k) s += (k ? ", " : "") + std::to_string(frames[k]);
    s += " of the sentence, rendered by the AAM from the parameters at the reference pose (lower face). Top row: the truth (the "
         "AAM reconstruction of the tracked face); then each method from the audio alone.</p><table class='frames'>";
    s += "<tr><td>truth</td><td><img src='" + framesRow(in.aam, clip->aam.cast<double>(), frames) + "'></td></tr>";
    for (const auto& m : in.config.methods)
        if (r.examplePredictions.count(m))
            s += "<tr><td>" + escape(m) + "</td><td><img src='" + framesRow(in.aam, r.examplePredictions.at(m), frames) +
                 "'></td></tr>";
    return s + "</table>";
}

}  // namespace

std::string base64(const std::vector<uint8_t>& bytes) {
    static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    out.reserve((bytes.size() + 2) / 3 * 4);
    for (size_t i = 0; i < bytes.size(); i += 3) {
        const uint32_t n = uint32_t(bytes[i]) << 16 | (i + 1 < bytes.size() ? uint32_t(bytes[i + 1]) << 8 : 0) |
                           (i + 2 < bytes.size() ? uint32_t(bytes[i + 2]) : 0);
        out += k[n >> 18 & 63];
        out += k[n >> 12 & 63];
        out += i + 1 < bytes.size() ? k[n >> 6 & 63] : '=';
        out += i + 2 < bytes.size() ? k[n & 63] : '=';
    }
    return out;
}

std::string reportHtml(const ReportInputs& in) {
    const Json& p = in.summary.at("protocol");
    const Json& sg = p.at("sgplvm");
    std::string s =
        "<!DOCTYPE html><html><head><meta charset='utf-8'><title>mouthpiece evaluation</title><style>"
        "body{font-family:sans-serif;max-width:1100px;margin:1em auto;padding:0 1em;color:#222}"
        "table{border-collapse:collapse;margin:.5em 0 1.5em}td,th{border:1px solid #ccc;padding:3px 7px;"
        "font-size:13px;text-align:right}td:first-child,th:first-child{text-align:left}.small{font-size:11px;"
        "text-align:left}.sw{display:inline-block;width:10px;height:10px;margin-right:5px}.charts svg{margin:0 "
        "10px 10px 0}.frames img{image-rendering:pixelated;max-width:100%}.note{background:#f6f6f0;padding:.5em "
        "1em;border-left:3px solid #bb9}</style></head><body>";
    s += "<h1>Speech to face: evaluation</h1><p>Repeated random subsampling as in Deena &amp; Galata (sec. 4.3): " +
         std::to_string(in.runs.size()) + " of " + std::to_string(p.at("runs").get<int>()) +
         " runs finished; each trains every method on " + std::to_string(p.at("train").get<int>()) +
         " clips and tests on " + std::to_string(p.at("test").get<int>()) +
         " other clips from their audio alone (seed of run r = " + std::to_string(in.config.seed) +
         " + r). SGPLVM: q = " + std::to_string(sg.at("latent_dim").get<int>()) + ", " +
         sg.at("approx").get<std::string>() +
         " with " + std::to_string(sg.at("inducing").get<int>()) + " inducing points, " +
         std::to_string(sg.at("iterations").get<int>()) + " training iterations, " +
         std::to_string(sg.at("refine_iterations").get<int>()) +
         " refinement iterations at synthesis (none for sgplvm-bc, the back-constraint alone); its variants share one "
         "trained model per run.</p>";
    s += "<p>Scores: <b>rms_aam</b> RMS error of the AAM parameters over usable test frames; <b>lmd_px</b> mean "
         "distance (pixels) of the 20 mouth landmarks reconstructed from the parameters, against the tracked ones "
         "brought to the AAM's reference pose by a similarity alignment per frame (head motion removed); <b>mouth_corr</b> correlation of predicted and tracked mouth opening per "
         "sentence; <b>rms_delta</b> RMS error of frame-to-frame changes (motion). Lower is better except "
         "mouth_corr.</p>";
    s += "<h2>Scores (mean &#177; standard deviation over runs)</h2>" + summaryTable(in);
    s += "<h2>RMS errors per method (the paper's Fig. 3)</h2><div class='charts'>" +
         barChart(in, "rms_aam", "RMS error of AAM parameters") + barChart(in, "lmd_px", "mouth landmark distance (px)") +
         barChart(in, "mouth_corr", "mouth-opening correlation") + barChart(in, "rms_delta", "RMS error of motion") +
         "</div>";
    s += "<h2>Paired tests over runs</h2><p>Differences are first minus second method; p-values two-sided (paired "
         "t-test; exact Wilcoxon signed-rank, whose smallest possible p with n runs is 2/2<sup>n</sup>).</p>" +
         testsTable(in.summary.at("paired_tests"));
    s += "<h2>rms_aam per run</h2>" + perRunTable(in);
    if (!in.runs.empty()) s += exampleSection(in);
    if (in.summary.contains("strangers")) {
        const Json& st = in.summary.at("strangers");
        std::vector<std::pair<std::string, Scores>> rows;
        for (const auto& [m, sc] : st.at("methods").items()) rows.emplace_back(m, Scores::fromJson(sc));
        s += "<h2>Strangers' voices</h2><p>The models of run " + std::to_string(st.at("models_of_run").get<int>()) +
             ", trained on speaker s1 alone, driven by the voices of " +
             std::to_string(in.strangers ? in.strangers->clips.size() : 0) +
             " clips of other GRID speakers (audio normalised by the same running CMVN). The only score comparable "
             "with s1's is <b>mouth_corr</b>: the predicted mouth opening (of s1's face) against the opening of the "
             "speaker's own tracked mouth.</p><p class='note'>lmd_px is <b>not comparable</b> across faces: it "
             "measures s1's mouth landmarks against another person's face in another position and size. rms_aam "
             "and rms_delta compare with the strangers' projection onto s1's AAM, which does not describe another "
             "face; they are shown for completeness only.</p>" +
             scoresTable(rows);
    }
    s += "<p class='small'>Data: the GRID audio-visual corpus (Cooke, Barker, Cunningham and Shao 2006, J. Acoust. "
         "Soc. Am. 120(5):2421&ndash;2424), CC BY 4.0.</p></body></html>\n";
    return s;
}

}  // namespace mp::experiment
