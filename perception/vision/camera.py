"""Frame sources: an image file, a camera (OpenCV VideoCapture) or a video file through the same path.

A camera source hands out one fresh frame per :meth:`CaptureSource.read`: the first call discards
``warmup_frames`` (auto exposure settles), later calls first grab and drop ``flush_frames`` that
the driver may have buffered while the assistant was talking, so the frame is of *now*. A video
file goes through exactly the same code, which is how the camera path is tested without a camera
(on a file, flushing skips that many frames per read).

Errors are one line: :class:`ImageError` for an image file that is missing or that OpenCV cannot
decode, :class:`CameraError` for a camera that does not open or a frame that cannot be read.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Protocol, runtime_checkable

import cv2
import numpy as np

__all__ = ["ImageError", "CameraError", "MAX_IMAGE_PIXELS", "image_size_from_header", "gate_image_bytes",
           "check_pixels", "decode_gated", "CaptureOptions", "FrameSource", "ImageFileSource", "CaptureSource",
           "read_image", "open_camera", "open_source", "IMAGE_SUFFIXES", "VIDEO_SUFFIXES"]

IMAGE_SUFFIXES = frozenset({".jpg", ".jpeg", ".jpe", ".png", ".bmp", ".dib", ".tif", ".tiff", ".webp", ".ppm",
                            ".pgm", ".pbm", ".pnm", ".jp2", ".sr", ".ras", ".exr", ".hdr", ".pic", ".avif"})
VIDEO_SUFFIXES = frozenset({".mp4", ".avi", ".mov", ".mkv", ".webm", ".m4v", ".mpg", ".mpeg", ".wmv", ".flv",
                            ".mjpeg", ".mjpg", ".ogv", ".3gp"})


class ImageError(ValueError):
    """An image file that is missing or cannot be decoded (one line naming the file)."""


class CameraError(RuntimeError):
    """A camera or video that does not open, or a frame that cannot be read (one line)."""


@dataclass(frozen=True)
class CaptureOptions:
    """``warmup_frames`` dropped after opening; ``flush_frames`` dropped before every later read;
    ``width_px``/``height_px`` requested from a camera when set (the driver may ignore them)."""

    warmup_frames: int = 5
    flush_frames: int = 4
    width_px: int | None = None
    height_px: int | None = None

    def __post_init__(self) -> None:
        if self.warmup_frames < 0 or self.flush_frames < 0:
            raise ValueError(f"warmup_frames/flush_frames: expected >= 0, got {self.warmup_frames}/{self.flush_frames}")


@runtime_checkable
class FrameSource(Protocol):
    name: str

    def read(self) -> np.ndarray:
        """One BGR uint8 frame."""
        ...

    def close(self) -> None:
        ...


MAX_IMAGE_PIXELS = 50_000_000   # decoded BGR: 150 MB; a photo or camera frame is far smaller
MAX_IMAGE_BYTES = 512 << 20


def _quiet_opencv() -> None:
    """OpenCV prints its own WARN lines for files it cannot decode; the one-line error says it."""
    try:
        cv2.utils.logging.setLogLevel(cv2.utils.logging.LOG_LEVEL_ERROR)
    except AttributeError:  # pragma: no cover - builds without cv2.utils.logging
        pass


def image_size_from_header(data: bytes) -> tuple[int, int] | None:
    """Width and height as the file's header claims them (PNG, JPEG, BMP, WebP, PNM), read
    before decoding so a small file claiming a huge picture is refused; None if not found."""
    b = bytes(data[:64])
    if b[:8] == b"\x89PNG\r\n\x1a\n" and len(b) >= 24:
        return int.from_bytes(b[16:20], "big"), int.from_bytes(b[20:24], "big")
    if b[:2] == b"BM" and len(b) >= 26:
        return abs(int.from_bytes(b[18:22], "little", signed=True)), abs(int.from_bytes(b[22:26], "little", signed=True))
    if b[:4] == b"RIFF" and b[8:12] == b"WEBP" and len(b) >= 30:
        kind = b[12:16]
        if kind == b"VP8X":
            return 1 + int.from_bytes(b[24:27], "little"), 1 + int.from_bytes(b[27:30], "little")
        if kind == b"VP8L":
            bits = int.from_bytes(b[21:25], "little")
            return 1 + (bits & 0x3FFF), 1 + ((bits >> 14) & 0x3FFF)
        if kind == b"VP8 ":
            return int.from_bytes(b[26:28], "little") & 0x3FFF, int.from_bytes(b[28:30], "little") & 0x3FFF
    if b[:2] == b"\xff\xd8":
        return _jpeg_size(data)
    if len(b) > 2 and b[:1] == b"P" and b[1:2] in b"123456":
        parts = b[2:200].split()
        if len(parts) >= 2 and parts[0].isdigit() and parts[1].isdigit():
            return int(parts[0]), int(parts[1])
    return None


def _jpeg_size(data: bytes) -> tuple[int, int] | None:
    i, n = 2, len(data)
    while i + 9 < n:
        if data[i] != 0xFF:
            i += 1
            continue
        marker = data[i + 1]
        if marker in (0xD8, 0x01) or 0xD0 <= marker <= 0xD7 or marker == 0xFF:
            i += 1 if marker == 0xFF else 2
            continue
        length = int.from_bytes(data[i + 2:i + 4], "big")
        if 0xC0 <= marker <= 0xCF and marker not in (0xC4, 0xC8, 0xCC):
            return int.from_bytes(data[i + 7:i + 9], "big"), int.from_bytes(data[i + 5:i + 7], "big")
        if length < 2:
            return None
        i += 2 + length
    return None


def check_pixels(width: int, height: int, max_pixels: int, what: str = "image") -> None:
    """:class:`ImageError` for a picture of no pixels or of more than ``max_pixels``."""
    if width <= 0 or height <= 0:
        raise ImageError(f"{what}: expected a width and height above 0, got {width}x{height}")
    if width * height > max_pixels:
        raise ImageError(f"{what} too large: expected at most {max_pixels} pixels, got {width}x{height}")


def gate_image_bytes(data: bytes, max_pixels: int, what: str = "frame") -> tuple[str, int, int]:
    """The gate for encoded pictures from outside (a client's frame): ``("jpeg"|"png", width,
    height)``. JPEG or PNG by their magic bytes only (never by a name or a header a client sets);
    the size is read from the header (a JPEG's SOF of any kind: baseline, progressive, lossless,
    arithmetic; fill bytes before markers skipped) and checked before anything is decoded."""
    b = bytes(data[:32])
    if b[:8] == b"\x89PNG\r\n\x1a\n":
        if len(b) < 24 or b[12:16] != b"IHDR":
            raise ImageError(f"{what}: a PNG without its IHDR header (truncated or corrupt)")
        kind, size = "png", (int.from_bytes(b[16:20], "big"), int.from_bytes(b[20:24], "big"))
    elif b[:3] == b"\xff\xd8\xff":
        kind, size = "jpeg", _jpeg_size(data)
        if size is None:
            raise ImageError(f"{what}: a JPEG whose header gives no width and height (no frame header before the data)")
    else:
        head = b[:4].hex() or "nothing"
        raise ImageError(f"{what}: expected JPEG or PNG bytes, got {len(data)} bytes starting {head}")
    check_pixels(size[0], size[1], max_pixels, what)
    return kind, size[0], size[1]


def decode_gated(data: bytes, max_pixels: int, what: str = "frame") -> np.ndarray:
    """JPEG or PNG bytes through :func:`gate_image_bytes`, then decoded (BGR); the decoded size
    must be the one the header gave. :class:`ImageError`, one line, for anything else."""
    kind, width, height = gate_image_bytes(data, max_pixels, what)
    _quiet_opencv()
    try:
        image = cv2.imdecode(np.frombuffer(data, dtype=np.uint8), cv2.IMREAD_COLOR)
    except cv2.error as exc:
        reason = next((ln.strip() for ln in str(exc).splitlines() if "error:" in ln), "decoding failed")
        raise ImageError(f"{what}: OpenCV cannot decode this {kind.upper()} ({reason[:120]})") from None
    if image is None or image.size == 0:
        raise ImageError(f"{what}: expected {kind.upper()} bytes OpenCV can decode, got corrupt or truncated data")
    if image.shape[1] != width or image.shape[0] != height:
        raise ImageError(f"{what}: the header says {width}x{height}, the picture is {image.shape[1]}x{image.shape[0]}")
    return image


def read_image(path: str | Path) -> np.ndarray:
    """A BGR uint8 image from a file; :class:`ImageError` ("cannot read image X: ...") otherwise.

    The size the header claims is checked before decoding (at most ``MAX_IMAGE_PIXELS``)."""
    if str(path) == "":
        raise ImageError("cannot read image: expected a file name, got an empty path")
    p = Path(path).expanduser()
    if not p.exists():
        raise ImageError(f"cannot read image {p}: no such file")
    if p.is_dir():
        raise ImageError(f"cannot read image {p}: it is a directory")
    if not p.is_file():
        raise ImageError(f"cannot read image {p}: expected a regular file (not a FIFO or device)")
    if p.stat().st_size > MAX_IMAGE_BYTES:
        raise ImageError(f"cannot read image {p}: the file is over {MAX_IMAGE_BYTES >> 20} MiB")
    try:
        data = np.fromfile(str(p), dtype=np.uint8)  # works for any path, unlike cv2.imread
    except OSError as exc:
        raise ImageError(f"cannot read image {p}: {exc.strerror or exc}") from None
    if data.size == 0:
        raise ImageError(f"cannot read image {p}: the file is empty")
    claimed = image_size_from_header(data[:1 << 20].tobytes())
    if claimed is not None and claimed[0] * claimed[1] > MAX_IMAGE_PIXELS:
        raise ImageError(f"cannot read image {p}: its header says {claimed[0]}x{claimed[1]} pixels; "
                         f"at most {MAX_IMAGE_PIXELS // 1_000_000} megapixels are decoded")
    _quiet_opencv()
    try:
        image = cv2.imdecode(data, cv2.IMREAD_COLOR)
    except cv2.error as exc:
        reason = next((ln.strip() for ln in str(exc).splitlines() if "error:" in ln), "decoding failed")
        raise ImageError(f"cannot read image {p}: OpenCV cannot decode it ({reason[:120]})") from None
    if image is None or image.size == 0:
        kind = f"'{p.suffix}' files" if p.suffix else "this file"
        raise ImageError(f"cannot read image {p}: OpenCV cannot decode {kind} (unsupported format or corrupt data)")
    return image


class ImageFileSource:
    """The same still image on every read (``--image FILE``)."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.name = f"image {self.path}"
        self._image = read_image(self.path)

    def read(self) -> np.ndarray:
        return self._image.copy()

    def close(self) -> None:
        pass

    def __enter__(self) -> "ImageFileSource":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


class CaptureSource:
    """A camera index or a video file read through OpenCV VideoCapture, one fresh frame per read."""

    def __init__(self, device: int | str | Path, options: CaptureOptions = CaptureOptions()) -> None:
        self.options = options
        self.frames_read = 0      # frames taken from the stream, dropped ones included
        self._started = False
        if isinstance(device, int):
            self.name = f"camera {device}"
            cap = cv2.VideoCapture(device)
        else:
            path = Path(device).expanduser()
            self.name = f"video {path}"
            if not path.is_file():
                raise CameraError(f"cannot open {self.name}: no such file")
            cap = cv2.VideoCapture(str(path))
        if not cap.isOpened():
            cap.release()
            hint = " (is it connected and free? try another index)" if isinstance(device, int) else \
                " (OpenCV cannot decode this video)"
            raise CameraError(f"cannot open {self.name}{hint}")
        if isinstance(device, int):
            cap.set(cv2.CAP_PROP_BUFFERSIZE, 1)
            if options.width_px:
                cap.set(cv2.CAP_PROP_FRAME_WIDTH, options.width_px)
            if options.height_px:
                cap.set(cv2.CAP_PROP_FRAME_HEIGHT, options.height_px)
        self._cap = cap

    def read(self) -> np.ndarray:
        if self._cap is None:
            raise CameraError(f"{self.name} is closed")
        drop = self.options.flush_frames if self._started else self.options.warmup_frames
        self._started = True
        for _ in range(drop):
            if not self._cap.grab():
                raise CameraError(f"{self.name}: no frame after {self.frames_read} frames (stream ended or disconnected)")
            self.frames_read += 1
        ok, frame = self._cap.read()
        if not ok or frame is None or frame.size == 0:
            raise CameraError(f"{self.name}: frame {self.frames_read} could not be read or decoded "
                              f"(stream ended or disconnected)")
        self.frames_read += 1
        return frame

    def read_frames(self, count: int) -> list[np.ndarray]:
        """``count`` consecutive frames of now (the first one as :meth:`read`, the rest straight after),
        for voting detections over frames; a stream that ends early gives the frames it had."""
        if count < 1:
            raise ValueError(f"count: expected at least 1 frame, got {count}")
        frames = [self.read()]
        while len(frames) < count and self._cap is not None:
            ok, frame = self._cap.read()
            if not ok or frame is None or frame.size == 0:
                break
            self.frames_read += 1
            frames.append(frame)
        return frames

    def close(self) -> None:
        if self._cap is not None:
            self._cap.release()
            self._cap = None

    def __enter__(self) -> "CaptureSource":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __del__(self) -> None:  # pragma: no cover - best effort
        try:
            self.close()
        except Exception:
            pass


def open_camera(spec: int | str | Path, options: CaptureOptions = CaptureOptions()) -> CaptureSource:
    """``--camera INDEX|FILE``: a digit string or int opens that camera, anything else a video file."""
    if isinstance(spec, int):
        return CaptureSource(spec, options)
    text = str(spec).strip()
    if text.isdigit():
        return CaptureSource(int(text), options)
    return CaptureSource(Path(text), options)


def open_source(spec: int | str | Path, options: CaptureOptions = CaptureOptions()) -> FrameSource:
    """Any of the above by its look: a camera index, an image file (by suffix) or a video file."""
    if isinstance(spec, int) or str(spec).strip().isdigit():
        return open_camera(spec, options)
    path = Path(spec).expanduser()
    if path.suffix.lower() in VIDEO_SUFFIXES:
        return CaptureSource(path, options)
    if path.suffix.lower() in IMAGE_SUFFIXES or not path.exists():
        return ImageFileSource(path)
    try:
        return ImageFileSource(path)
    except ImageError:
        return CaptureSource(path, options)
