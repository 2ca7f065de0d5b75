// A model file on held-out clips, as a user would meet it: its live
// (streaming) synthesis and offline variants scored against the speakers'
// own tracked faces, with per-frame cost and the articulation (predicted to true
// mouth-opening spread); optionally beside the comparison's baselines
// trained on the model's own training clips (its info/training_clips).
//
// usage: bench_stream MODEL CORPUS [CLIP_LIST|all] [--baselines] [--voice DIR]... [--strangers CORPUS]
//                     [--alignments DIR [--dictionary FILE]]
//   CLIP_LIST defaults to models/splits/test.txt ("all": every clip of
//   CORPUS). Each --voice DIR also scores a text-to-speech voice saying those
//   clips' sentences in the speaker's timing (DIR/ID.wav, tools/tts_voices.py)
//   against the speaker's real mouth; --strangers scores every clip of another
//   corpus (other speakers, projected onto the same AAM) against their own
//   tracked mouths. The baselines are trained once and scored on every set.
//   "stream-warm" is the stream whose normaliser has already heard the clip
//   once (a second pass; its first pass is "stream", every clip a cold start
//   of about 3 s): the gap between them is the live normaliser's warm-up cost.
//   The last set also gets a per-clip table of the stream against the
//   audio-energy baseline (trained even without --baselines). With a model that has avatar channels,
//   each set also gets their agreement: every channel of the stream's face
//   against the same channel of the tracked face (correlation per clip,
//   averaged), beside how much the tracked channel moves; with --alignments
//   (the clips' word alignments, DIR/ID.align; the dictionary defaults to
//   Debian's CMU dictionary) the sets of CORPUS's clips (the speaker's and the
//   voices') also get the visemes' frame accuracy against the labels
//   (train/viseme_labels.hpp), beside the majority class's, and a confusion summary.
#include <algorithm>
#include <array>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "common/text.hpp"
#include "eval/metrics.hpp"
#include "experiment/model_method.hpp"
#include "experiment/protocol.hpp"
#include "io/corpus.hpp"
#include "media/audio_file.hpp"
#include "synth/synthesizer.hpp"
#include "train/training_clips.hpp"
#include "train/viseme_labels.hpp"

using namespace mp;

namespace {

std::vector<std::string> readIds(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error("cannot open " + path);
    std::vector<std::string> ids;
    for (std::string line; std::getline(in, line);)
        if (!line.empty() && line[0] != '#') ids.push_back(line);
    return ids;
}

double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

// Scores of one method's predictions (a row per video frame) over the clips.
struct Row {
    std::string name;
    double rms = 0, lmd = 0, corr = 0, spread = 0, usPerFrame = 0;
    std::vector<double> clipCorr;  // per clip (NaN where too few usable frames)
};

// Standard deviation of x.
double sd(const Eigen::VectorXd& x) { return std::sqrt((x.array() - x.mean()).square().mean()); }

Row score(const std::string& name, const std::vector<eval::EvalSequence>& seqs,
          const std::vector<Eigen::MatrixXd>& predicted, const aam::AamModel& aam) {
    Row row;
    row.name = name;
    std::vector<Eigen::MatrixXd> p, t;
    std::vector<double> corr, spread;
    double lmdSum = 0, lmdFrames = 0;
    for (size_t i = 0; i < seqs.size(); ++i) {
        const auto& s = seqs[i];
        std::vector<Eigen::Index> rows;
        for (Eigen::Index k = 0; k < s.visual.rows(); ++k)
            if (s.usable[size_t(k)]) rows.push_back(k);
        if (rows.size() < 3) {
            row.clipCorr.push_back(std::nan(""));
            continue;
        }
        Eigen::MatrixXd lm(s.visual.rows(), 136);
        for (Eigen::Index k = 0; k < lm.rows(); ++k)
            lm.row(k) = aam.shapeFromParams(predicted[i].row(k).transpose().cast<float>()).cast<double>().transpose();
        p.push_back(predicted[i](rows, Eigen::all));
        t.push_back(s.visual(rows, Eigen::all));
        const Eigen::MatrixXd predLm = lm(rows, Eigen::all), trueLm = s.landmarks(rows, Eigen::all);
        lmdSum += eval::mouthLandmarkDistance(predLm, trueLm) * double(rows.size());
        lmdFrames += double(rows.size());
        const Eigen::VectorXd po = eval::mouthOpening(predLm), to = eval::mouthOpening(trueLm);
        corr.push_back(eval::pearson(po, to));
        row.clipCorr.push_back(corr.back());
        spread.push_back(sd(po) / sd(to));
    }
    auto mean = [](const std::vector<double>& v) {
        double sum = 0;
        int n = 0;
        for (double x : v)
            if (std::isfinite(x)) sum += x, ++n;
        return n ? sum / n : std::nan("");
    };
    row.rms = eval::rmsError(p, t);
    row.lmd = lmdSum / lmdFrames;
    row.corr = mean(corr);
    row.spread = mean(spread);
    return row;
}

// The live synthesiser fed in 10 ms chunks; the frame nearest each video
// frame's centre. With `warm`, the clip is first streamed once (padded to
// whole 10 ms hops, so the second pass keeps the frame grid) and the second
// pass is returned.
Eigen::MatrixXd streamed(const synth::Model& model, const train::AudioTrack& audio, Eigen::Index videoFrames,
                         bool warm, double& seconds, long& frames) {
    synth::StreamingSynthesizer stream(model, audio.sampleRate);
    std::vector<float> p;
    auto collect = [&](const synth::StreamFrame& f) { p.insert(p.end(), f.params, f.params + model.paramCount()); };
    const size_t chunk = size_t(audio.sampleRate / 100);
    auto pushAll = [&](const std::vector<float>& samples) {
        for (size_t i = 0; i < samples.size(); i += chunk)
            stream.push(samples.data() + i, std::min(chunk, samples.size() - i), collect);
    };
    Eigen::Index skip = 0;
    if (warm) {
        std::vector<float> preRoll = audio.samples;
        preRoll.resize((preRoll.size() + chunk - 1) / chunk * chunk, 0.0f);
        pushAll(preRoll);
        skip = Eigen::Index(preRoll.size() / chunk);
    }
    const double t0 = now();
    pushAll(audio.samples);
    stream.finish(collect);
    seconds += now() - t0;
    const Eigen::Index T = Eigen::Index(p.size()) / model.paramCount() - skip;
    frames += T;
    using RowMat = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    const Eigen::MatrixXf all = Eigen::Map<RowMat>(p.data() + skip * model.paramCount(), T, model.paramCount());
    const synth::FrameRates rates = model.frameRates();
    Eigen::MatrixXd out(videoFrames, all.cols());
    for (Eigen::Index t = 0; t < videoFrames; ++t)
        out.row(t) = all.row(std::min<Eigen::Index>(rates.encoderFrame(t), T - 1)).cast<double>();
    return out;
}

// One set of clips to score: the speaker's own audio, a TTS voice saying the
// same sentences, or other speakers.
struct EvalSet {
    std::string label;
    std::vector<train::TrainingClip> clips;
    std::vector<eval::EvalSequence> seqs;
};

EvalSet evalSet(std::string label, std::vector<train::TrainingClip> clips, const synth::Model& model) {
    EvalSet set{std::move(label), std::move(clips), {}};
    for (const auto& c : set.clips) set.seqs.push_back(experiment::evalSequenceOf(c, model.front, model.aam));
    return set;
}

// The model's own rows: the stream, the encoder offline, the paper's A and B.
std::vector<Row> modelRows(const synth::Model& model, const EvalSet& set) {
    std::vector<Row> rows;
    for (const bool warm : {false, true}) {
        std::vector<Eigen::MatrixXd> predicted;
        double seconds = 0;
        long frames = 0;
        for (size_t i = 0; i < set.clips.size(); ++i)
            predicted.push_back(
                streamed(model, set.clips[i].audio.front(), set.seqs[i].visual.rows(), warm, seconds, frames));
        Row r = score(warm ? "stream-warm" : "stream", set.seqs, predicted, model.aam);
        r.usPerFrame = 1e6 * seconds / double(frames);
        rows.push_back(r);
    }
    experiment::ModelMethod offline(model);
    for (const auto& [name, init, iterations] :
         {std::tuple{"offline-bc", synth::LatentInit::BackConstraint, 0},
          std::tuple{"offline-A-20", synth::LatentInit::BackConstraint, 20},
          std::tuple{"offline-B-20", synth::LatentInit::Hmm, 20}}) {
        offline.setVariant(name, init, iterations);
        std::vector<Eigen::MatrixXd> predicted;
        const double t0 = now();
        long frames = 0;
        for (const auto& s : set.seqs) {
            predicted.push_back(offline.predict(s.audio));
            frames += s.audio.rows();
        }
        Row r = score(name, set.seqs, predicted, model.aam);
        r.usPerFrame = 1e6 * (now() - t0) / double(frames);
        rows.push_back(r);
    }
    return rows;
}

void printRows(const EvalSet& set, const std::vector<Row>& rows) {
    std::printf("\n%s: %zu clips; mouth opening over usable frames, spread = predicted / true SD (mean over clips)\n",
                set.label.c_str(), set.clips.size());
    std::printf("%-16s %10s %8s %11s %8s %13s\n", "method", "rms_aam", "lmd_px", "mouth_corr", "spread",
                "us_per_frame");
    for (const auto& r : rows)
        std::printf("%-16s %10.4g %8.3f %11.3f %8.3f %13.1f\n", r.name.c_str(), r.rms, r.lmd, r.corr, r.spread,
                    r.usPerFrame);
    std::fflush(stdout);
}

// The visemes of the stream's faces (and of the tracked faces, through the
// same regression) against the labels from the word alignments, frame by frame.
struct VisemeScores {
    static constexpr int V = synth::kVisemeCount;
    long frames = 0, streamRight = 0, trackedRight = 0;
    double streamTrueWeight = 0;                   // the weight the stream gives the labelled viseme
    std::array<std::array<long, V>, V> confusion{};  // [label][the stream's most weighted]
    std::array<long, V> perLabel{};

    static int top(const std::array<float, V>& w) { return int(std::max_element(w.begin(), w.end()) - w.begin()); }

    void add(int label, const std::array<float, V>& stream, const std::array<float, V>& tracked) {
        if (label < 0) return;
        ++frames;
        ++perLabel[size_t(label)];
        const int s = top(stream);
        ++confusion[size_t(label)][size_t(s)];
        streamRight += s == label;
        trackedRight += top(tracked) == label;
        streamTrueWeight += stream[size_t(label)];
    }

    void print(const std::string& label) const {
        const int majorityClass = int(std::max_element(perLabel.begin(), perLabel.end()) - perLabel.begin());
        const long majority = perLabel[size_t(majorityClass)];
        std::printf("\n%s: visemes against the word alignments' labels (%ld frames at 25 Hz)\n", label.c_str(), frames);
        std::printf("frame accuracy: stream %.3f, tracked face %.3f, majority class (%s) %.3f; "
                    "mean weight on the labelled viseme %.3f\n",
                    double(streamRight) / double(frames), double(trackedRight) / double(frames),
                    synth::kVisemeNames[size_t(majorityClass)], double(majority) / double(frames),
                    streamTrueWeight / double(frames));
        std::printf("%-6s %7s %8s  %s\n", "label", "share", "recall", "the stream's choices for it (share)");
        for (int v = 0; v < V; ++v) {
            if (perLabel[size_t(v)] == 0) continue;
            const auto& chosen = confusion[size_t(v)];
            std::array<int, V> order{};
            for (int k = 0; k < V; ++k) order[size_t(k)] = k;
            std::sort(order.begin(), order.end(), [&](int a, int b) { return chosen[size_t(a)] > chosen[size_t(b)]; });
            std::string top3;
            for (int k = 0; k < 3 && chosen[size_t(order[size_t(k)])] > 0; ++k) {
                const int c = order[size_t(k)];
                const long percent = std::lround(100.0 * double(chosen[size_t(c)]) / double(perLabel[size_t(v)]));
                top3 += std::string(k ? ", " : "") + synth::kVisemeNames[size_t(c)] + " " + std::to_string(percent) + "%";
            }
            std::printf("%-6s %7.3f %8.3f  %s\n", synth::kVisemeNames[size_t(v)],
                        double(perLabel[size_t(v)]) / double(frames),
                        double(confusion[size_t(v)][size_t(v)]) / double(perLabel[size_t(v)]), top3.c_str());
        }
    }
};

// Avatar channels of the stream's predicted faces against the tracked faces'.
void printChannelAgreement(const synth::Model& model, const EvalSet& set) {
    if (!model.avatar) return;
    constexpr int K = 1 + synth::kBlendshapeCount;  // mouthOpen, then the blend shapes
    std::vector<std::vector<double>> corr(K);
    std::vector<double> activity(K, 0.0);
    int clips = 0;
    VisemeScores visemes;
    for (size_t i = 0; i < set.clips.size(); ++i) {
        double seconds = 0;
        long frames = 0;
        const Eigen::MatrixXd p = streamed(model, set.clips[i].audio.front(), set.seqs[i].visual.rows(), false, seconds, frames);
        std::vector<std::array<double, K>> predicted, tracked;
        for (Eigen::Index t = 0; t < p.rows(); ++t) {
            if (!set.seqs[i].usable[size_t(t)]) continue;
            const Eigen::VectorXf lm = model.aam.shapeFromParams(p.row(t).transpose().cast<float>());
            const Eigen::VectorXf real = set.seqs[i].landmarks.row(t).transpose().cast<float>();
            const synth::AvatarFrame a = synth::avatarFrame(*model.avatar, lm.data()), b = synth::avatarFrame(*model.avatar, real.data());
            std::array<double, K> x{}, y{};
            x[0] = a.mouthOpen, y[0] = b.mouthOpen;
            for (int k = 0; k < synth::kBlendshapeCount; ++k) x[size_t(k) + 1] = a.blendshapes[size_t(k)], y[size_t(k) + 1] = b.blendshapes[size_t(k)];
            predicted.push_back(x);
            tracked.push_back(y);
            if (!set.clips[i].visemes.empty()) visemes.add(set.clips[i].visemes[size_t(t)], a.visemes, b.visemes);
        }
        if (predicted.size() < 3) continue;
        ++clips;
        for (int k = 0; k < K; ++k) {
            Eigen::VectorXd x(predicted.size()), y(predicted.size());
            for (size_t t = 0; t < predicted.size(); ++t) x[long(t)] = predicted[t][size_t(k)], y[long(t)] = tracked[t][size_t(k)];
            activity[size_t(k)] += sd(y);
            const double r = eval::pearson(x, y);
            if (std::isfinite(r)) corr[size_t(k)].push_back(r);
        }
    }
    std::printf("\n%s: avatar channels of the stream against the tracked face's (%d clips)\n", set.label.c_str(), clips);
    std::printf("%-22s %10s %12s\n", "channel", "mean_corr", "tracked_sd");
    for (int k = 0; k < K; ++k) {
        double sum = 0;
        for (double r : corr[size_t(k)]) sum += r;
        std::printf("%-22s %10.3f %12.3f\n", k == 0 ? "mouthOpen" : synth::kBlendshapeNames[size_t(k) - 1],
                    corr[size_t(k)].empty() ? std::nan("") : sum / double(corr[size_t(k)].size()),
                    activity[size_t(k)] / std::max(1, clips));
    }
    if (visemes.frames > 0) visemes.print(set.label);
    std::fflush(stdout);
}

const Row& rowNamed(const std::vector<Row>& rows, const std::string& name) {
    for (const auto& r : rows)
        if (r.name == name) return r;
    throw std::logic_error("no row " + name);
}

// Per clip: the stream's mouth-opening correlation against the energy baseline's.
void printAgainstEnergy(const EvalSet& set, const std::vector<Row>& rows) {
    const Row &stream = rowNamed(rows, "stream"), &energy = rowNamed(rows, "energy");
    std::printf("\n%s: per clip, mouth_corr of the stream and of the energy baseline\n", set.label.c_str());
    std::printf("%-24s %8s %8s %8s\n", "clip", "stream", "energy", "gain");
    int above = 0, scored = 0;
    for (size_t i = 0; i < set.clips.size(); ++i) {
        const double s = stream.clipCorr[i], e = energy.clipCorr[i];
        std::printf("%-24s %8.3f %8.3f %+8.3f\n", set.clips[i].id.c_str(), s, e, s - e);
        if (std::isfinite(s) && std::isfinite(e)) ++scored, above += s > e;
    }
    std::printf("stream above energy on %d of %d clips\n", above, scored);
    std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 3) {
        std::fprintf(stderr,
                     "usage: bench_stream MODEL CORPUS [CLIP_LIST|all] [--baselines] [--voice DIR]... "
                     "[--strangers CORPUS] [--alignments DIR [--dictionary FILE]]\n");
        return 2;
    }
    try {
        const synth::Model model = synth::Model::load(argv[1]);
        const io::Corpus corpus = io::loadCorpus(argv[2]);
        std::string list = "models/splits/test.txt", strangers, alignments, dictionary = train::kDebianCmuDictionary;
        std::vector<std::string> voiceDirs;
        bool withBaselines = false;
        for (int i = 3; i < argc; ++i) {
            const std::string a = argv[i];
            if (a == "--baselines")
                withBaselines = true;
            else if (a == "--voice" && i + 1 < argc)
                voiceDirs.push_back(argv[++i]);
            else if (a == "--strangers" && i + 1 < argc)
                strangers = argv[++i];
            else if (a == "--alignments" && i + 1 < argc)
                alignments = argv[++i];
            else if (a == "--dictionary" && i + 1 < argc)
                dictionary = argv[++i];
            else
                list = a;
        }
        std::vector<std::string> ids;
        if (list == "all")
            for (const auto& c : corpus.clips) ids.push_back(c.id);
        else
            ids = readIds(list);
        std::vector<train::TrainingClip> own = train::loadTrainingClips(corpus, ids, {});
        if (!alignments.empty())
            train::labelVisemes(own, alignments, train::Pronunciations::load(dictionary), synth::Model::kVideoFps);
        std::vector<EvalSet> sets;
        sets.push_back(evalSet(argv[2], own, model));
        for (const auto& dir : voiceDirs) {  // the voice's recording in place of the speaker's own
            std::vector<train::TrainingClip> clips = own;
            for (auto& c : clips) {
                media::AudioData a = media::readAudio(dir + "/" + c.id + ".wav");
                c.audio.front() = {std::move(a.samples), a.sampleRate};
            }
            sets.push_back(evalSet(argv[2] + std::string(" spoken by ") + dir, std::move(clips), model));
        }
        if (!strangers.empty()) {
            const io::Corpus other = io::loadCorpus(strangers);
            std::vector<std::string> all;
            for (const auto& c : other.clips) all.push_back(c.id);
            sets.push_back(evalSet(strangers, train::loadTrainingClips(other, all, {}), model));
        }
        std::vector<std::vector<Row>> rows;
        for (const auto& set : sets) {
            rows.push_back(modelRows(model, set));
            printRows(set, rows.back());
            printChannelAgreement(model, set);
        }

        // The comparison's methods, trained once on the model's training clips and scored on every set;
        // without --baselines only the energy envelope, for the per-clip table.
        const auto trained = model.info.find("training_clips");
        if (trained == model.info.end()) throw std::runtime_error("the model names no training clips");
        std::fprintf(stderr, "training the baselines on the model's %zu training clips...\n",
                     splitTrimmed(trained->second, ',').size());
        const auto trainClips = train::loadTrainingClips(corpus, splitTrimmed(trained->second, ','), {});
        std::vector<Eigen::MatrixXd> audio, visual;
        for (const auto& c : trainClips) {
            const auto s = experiment::evalSequenceOf(c, model.front, model.aam);
            audio.push_back(s.audio);
            visual.push_back(s.visual);
        }
        auto methods = experiment::comparisonBaselines(1, model.frameRates(), 10);
        std::vector<const char*> names = {"energy"};
        if (withBaselines) names = {"mean", "energy", "ridge", "knn", "voice-puppetry", "mlp", "tcn"};
        for (const char* name : names) {
            eval::AudioToVisual& m = *methods.at(name);
            const double t0 = now();
            m.train(audio, visual);
            std::fprintf(stderr, "  %s trained in %.0f s\n", name, now() - t0);
            for (size_t k = 0; k < sets.size(); ++k) {
                std::vector<Eigen::MatrixXd> predicted;
                for (const auto& s : sets[k].seqs) predicted.push_back(m.predict(s.audio));
                rows[k].push_back(score(name, sets[k].seqs, predicted, model.aam));
            }
        }
        for (size_t k = 0; k < sets.size(); ++k) printRows(sets[k], rows[k]);
        printAgainstEnergy(sets.back(), rows.back());
    } catch (const std::exception& e) {
        std::fprintf(stderr, "bench_stream: %s\n", e.what());
        return 1;
    }
    return 0;
}
