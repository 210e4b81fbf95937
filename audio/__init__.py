"""Speech in and out for the assistant: WAV loading, recognisers (whisper, pocketsphinx, vosk),
vocabulary repair, TTS, and the recorded and live speech channels.

Nothing heavy loads at import: models load on first use and are cached per process.
"""
from audio.channels import LiveChannel, RecordedChannel, ScriptError, open_live_channel, read_script
from audio.options import SpeechOptions, make_recognisers
from audio.recognition import BACKENDS, locate_model, make_recogniser
from audio.repair import Repair, repair_for, repair_text
from audio.transcript import Hypothesis, Recogniser, RecogniserError, Transcript
from audio.tts import Speaker, TTSError, synthesise
from audio.wav import AudioError, load_wav, to_mono_16k

__all__ = [
    "AudioError", "load_wav", "to_mono_16k",
    "Transcript", "Hypothesis", "Recogniser", "RecogniserError", "BACKENDS", "make_recogniser", "locate_model",
    "SpeechOptions", "make_recognisers",
    "Repair", "repair_text", "repair_for",
    "Speaker", "TTSError", "synthesise",
    "RecordedChannel", "LiveChannel", "open_live_channel", "read_script", "ScriptError",
]
