#!/usr/bin/env python3
"""Text-to-speech voices saying GRID sentences in the time of the real recording.

For every clip and voice: each word of the clip's alignment is spoken by the
voice on its own (Debian's festival, flite or espeak-ng), stretched in time to
the word's aligned duration without changing its pitch (sox tempo), and placed
where the speaker said it. The speech level is matched to the real recording's
and the recording's room noise (white, at the level of its quietest frames) is
added, so there is no digital silence. The result is 16 kHz mono, exactly as
long as the real recording, aligned word by word to its video frames: a
training (or test) voice for the same face motion.

    tools/tts_voices.py --voices models/splits/voices.txt --clips models/splits/train.txt \
        --align ../shared/data/grid-s1/align --video ../shared/data/grid-s1/video --out out/voices

A voice is ENGINE:NAME: festival:kal_diphone, flite:awb, espeak:en-us+m3. The
voices file has one voice per line and its role (train, validation, test);
--role keeps the voices of one role. Needs festival (and the voice packages), flite, espeak-ng, sox, ffmpeg
and numpy. Files already made are kept, so an interrupted run resumes.
"""
import argparse
import os
import subprocess
import sys
import tempfile
import wave
import zlib
from concurrent.futures import ProcessPoolExecutor

import numpy as np

RATE = 16000
ALIGN_UNITS = 25000  # GRID alignment times are in 1/25000 s
FRAME = 400          # 25 ms at 16 kHz, for levels


def read_wav(path):
    with wave.open(path) as w:
        if w.getnchannels() != 1 or w.getsampwidth() != 2 or w.getframerate() != RATE:
            raise ValueError(f'{path}: expected 16 kHz mono 16-bit')
        return np.frombuffer(w.readframes(w.getnframes()), '<i2').astype(np.float64)


def write_wav(path, x):
    tmp = f'{path}.{os.getpid()}.tmp'
    with wave.open(tmp, 'wb') as w:
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(RATE)
        w.writeframes(np.clip(np.round(x), -32768, 32767).astype('<i2').tobytes())
    os.replace(tmp, path)


def run(cmd, **kw):
    return subprocess.run(cmd, check=True, capture_output=True, **kw)


def speak(voice, word, out):
    """One word spoken by `voice`, 16 kHz mono, leading and trailing silence trimmed."""
    engine, name = voice.split(':', 1)
    text = word.upper() if len(word) == 1 else word  # letters by name ("A" is "ay")
    with tempfile.TemporaryDirectory() as tmp:
        raw = os.path.join(tmp, 'raw.wav')
        if engine == 'festival':
            run(['text2wave', '-eval', f'(voice_{name})', '-o', raw], input=text.encode())
        elif engine == 'flite':
            run(['flite', '-voice', name, '-t', text, '-o', raw])
        elif engine == 'espeak':
            run(['espeak-ng', '-v', name, '-w', raw, text])
        else:
            raise ValueError(f'unknown TTS engine in {voice!r} (festival, flite or espeak)')
        trimmed = os.path.join(tmp, 'word.wav')
        run(['sox', raw, '-r', str(RATE), '-c', '1', '-b', '16', trimmed,
             'silence', '1', '0.02', '0.5%', 'reverse', 'silence', '1', '0.02', '0.5%', 'reverse'])
        os.replace(trimmed, out)


def stretched(path, samples):
    """The word at `path` stretched (WSOLA, pitch kept) to exactly `samples` samples."""
    natural = len(read_wav(path)) / RATE
    factor = natural / (samples / RATE)
    y = np.frombuffer(run(['sox', path, '-t', 'raw', '-e', 'signed', '-b', '16', '-', 'tempo', '-s',
                           f'{factor:.5f}']).stdout, '<i2').astype(np.float64)
    return np.pad(y, (0, max(0, samples - len(y))))[:samples]


def levels(x):
    frames = x[:len(x) // FRAME * FRAME].reshape(-1, FRAME)
    return np.sort(np.sqrt((frames ** 2).mean(1)))


def words_of(align_file):
    for line in open(align_file):
        start, end, word = line.split()
        if word not in ('sil', 'sp'):
            yield int(start) * RATE // ALIGN_UNITS, int(end) * RATE // ALIGN_UNITS, word


def make_clip(job):
    voice, clip, args, words_dir = job
    out = os.path.join(args.out, voice_dir(voice), f'{clip}.wav')
    if os.path.exists(out):
        return
    reference = np.frombuffer(run(['ffmpeg', '-v', 'error', '-i', f'file:{os.path.join(args.video, clip + ".mpg")}',
                                   '-ac', '1', '-ar', str(RATE), '-f', 's16le', '-']).stdout, '<i2').astype(np.float64)
    x = np.zeros(len(reference))
    for start, end, word in words_of(os.path.join(args.align, f'{clip}.align')):
        end = min(end, len(x))
        if end <= start:
            continue
        y = stretched(os.path.join(words_dir, f'{word}.wav'), end - start)
        ramp = min(80, (end - start) // 4)  # 5 ms fades: no clicks at the word edges
        y[:ramp] *= np.linspace(0, 1, ramp)
        y[len(y) - ramp:] *= np.linspace(1, 0, ramp)
        x[start:end] += y
    ref, own = levels(reference), levels(x)
    speech = lambda q: np.sqrt((q[len(q) // 2:] ** 2).mean())  # the louder half of the frames
    if speech(own) > 0:
        x *= speech(ref) / speech(own)
    noise = ref[:len(ref) // 5].mean()  # the quietest fifth of the real recording's frames
    rng = np.random.default_rng(zlib.crc32(f'{voice}/{clip}'.encode()))
    write_wav(out, x + rng.normal(0, noise, len(x)))


def voice_dir(voice):
    return voice.replace(':', '-')


def read_list(path, role=None):
    rows = [l.split() for l in open(path) if l.strip() and not l.startswith('#')]
    return [r[0] for r in rows if role is None or r[1:2] == [role]]


def main():
    p = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    p.add_argument('--voices', required=True, help='file listing voices (ENGINE:NAME per line)')
    p.add_argument('--clips', required=True, help='file listing clip ids')
    p.add_argument('--align', required=True, help='directory of ID.align word alignments')
    p.add_argument('--video', required=True, help='directory of ID.mpg recordings (level and room noise)')
    p.add_argument('--out', required=True, help='output directory: OUT/ENGINE-NAME/ID.wav')
    p.add_argument('--role', help='only the voices of this role (train, validation, test)')
    p.add_argument('--jobs', type=int, default=os.cpu_count())
    args = p.parse_args()
    voices, clips = read_list(args.voices, args.role), read_list(args.clips)
    vocabulary = sorted({w for c in clips for _, _, w in words_of(os.path.join(args.align, f'{c}.align'))})
    jobs = []
    for voice in voices:
        words_dir = os.path.join(args.out, voice_dir(voice), 'words')
        os.makedirs(words_dir, exist_ok=True)
        for w in vocabulary:
            path = os.path.join(words_dir, f'{w}.wav')
            if not os.path.exists(path):
                speak(voice, w, path)
        jobs += [(voice, c, args, words_dir) for c in clips]
        print(f'{voice}: {len(vocabulary)} words', file=sys.stderr)
    done = 0
    with ProcessPoolExecutor(args.jobs) as pool:
        for _ in pool.map(make_clip, jobs, chunksize=8):
            done += 1
            if done % 200 == 0 or done == len(jobs):
                print(f'{done}/{len(jobs)} clips', file=sys.stderr)


if __name__ == '__main__':
    main()
