import type { AvatarChannelNames, SynthesisResult } from './index.js';
import type { TalkingFace } from './talking-face.js';
import type { MouthpieceFaceElement } from './element.js';

/** The part of a TalkingHead (npm @met4citizen/talkinghead) this adapter uses: its morph target states. */
export interface TalkingHeadLike {
  mtAvatar: Record<string, { realtime: number | null; needsUpdate: boolean }>;
}

export type TalkingHeadChannels = 'blendshapes' | 'visemes';

/** Drives the head's morph targets from the face's frames; stop() hands them back to TalkingHead. */
export declare function driveTalkingHead(
  head: TalkingHeadLike, face: TalkingFace | MouthpieceFaceElement, options?: { which?: TalkingHeadChannels },
): { targets: string[]; stop(): void };

/** TalkingHead's animation template (`anim` of speakAudio) for an offline result with avatar channels. */
export declare function talkingHeadAnimation(
  result: SynthesisResult, channels: AvatarChannelNames, options?: { which?: TalkingHeadChannels },
): { name: string; dt: number[]; vs: Record<string, number[]> };
