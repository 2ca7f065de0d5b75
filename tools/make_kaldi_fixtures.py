#!/usr/bin/env python3
"""Reference MFCCs for the kaldi preset, from torchaudio's Kaldi-compatible code.

For each clip below, decodes the audio track exactly as the C++ test does
(ffmpeg, 16 kHz mono int16 WAV) and computes torchaudio.compliance.kaldi.mfcc
with Kaldi compute-mfcc-feats defaults, except dither 0 (the project has no
dither). torchaudio's own defaults differ from Kaldi's in two places, so those
are passed explicitly: use_energy (Kaldi: true) and energy_floor (Kaldi: 0).

Writes tests/fixtures/kaldi_mfcc/<ID>.f32: little-endian float32, frames x 13,
row-major. Audio from the GRID corpus (Cooke, Barker, Cunningham & Shao 2006,
JASA 120(5):2421-2424; CC BY 4.0), speaker s1.

usage: tools/make_kaldi_fixtures.py [SHARED_DIR]   (default: ../shared beside the repo)
Needs python3-torchaudio and ffmpeg (run with Debian's /usr/bin/python3).
"""
import os
import subprocess
import sys
import tempfile
import wave

import numpy as np
import torch
import torchaudio.compliance.kaldi as kaldi

CLIPS = ["bbaf2n", "bgig9a", "bwaa1s", "lbij8p", "lrbe6n",
         "pbapzp", "pgid5s", "prwx9a", "sbit3s", "srbi1a"]

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def decode_16k_int16(video, wav_path):
    # Must match tests/native/test_audio_kaldi.cpp (decodeLikeFixture).
    subprocess.run(["ffmpeg", "-nostdin", "-v", "error", "-y", "-i", video, "-vn", "-ac", "1",
                    "-ar", "16000", "-c:a", "pcm_s16le", "-f", "wav", wav_path], check=True)
    with wave.open(wav_path, "rb") as w:
        assert w.getsampwidth() == 2 and w.getnchannels() == 1 and w.getframerate() == 16000
        return np.frombuffer(w.readframes(w.getnframes()), dtype="<i2")


def main():
    shared = sys.argv[1] if len(sys.argv) > 1 else os.path.join(REPO, "..", "shared")
    out_dir = os.path.join(REPO, "tests", "fixtures", "kaldi_mfcc")
    os.makedirs(out_dir, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        for clip in CLIPS:
            pcm = decode_16k_int16(os.path.join(shared, "data", "grid-s1", "video", clip + ".mpg"),
                                   os.path.join(tmp, clip + ".wav"))
            waveform = torch.from_numpy(pcm.astype(np.float32)).unsqueeze(0)  # int16 units, as Kaldi reads WAVs
            feats = kaldi.mfcc(waveform, sample_frequency=16000.0, frame_length=25.0, frame_shift=10.0,
                               snip_edges=True, round_to_power_of_two=True, dither=0.0,
                               remove_dc_offset=True, preemphasis_coefficient=0.97, window_type="povey",
                               num_mel_bins=23, low_freq=20.0, high_freq=0.0, num_ceps=13,
                               cepstral_lifter=22.0, use_energy=True, raw_energy=True,
                               energy_floor=0.0, htk_compat=False)
            feats.numpy().astype("<f4").tofile(os.path.join(out_dir, clip + ".f32"))
            print(f"{clip}: {pcm.size} samples -> {feats.shape[0]} x {feats.shape[1]}")


if __name__ == "__main__":
    main()
