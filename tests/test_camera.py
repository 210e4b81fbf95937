"""Frame sources: image files, and the camera path driven by a video file written here."""
from __future__ import annotations

import cv2
import numpy as np
import pytest

from perception.vision.camera import (CameraError, CaptureOptions, CaptureSource, ImageError, ImageFileSource,
                               open_camera, open_source, read_image)

N_FRAMES = 20


def frame_level(frame: np.ndarray) -> int:
    """Frame k of the test video is a flat gray of 10 * k (+5): recover k."""
    return int(round((float(frame.mean()) - 5) / 10.0))


@pytest.fixture
def video(tmp_path):
    path = tmp_path / "frames.avi"
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), 10.0, (64, 48))
    assert writer.isOpened(), "OpenCV cannot write MJPG AVI here"
    for k in range(N_FRAMES):
        writer.write(np.full((48, 64, 3), 10 * k + 5, np.uint8))
    writer.release()
    return path


def test_video_file_through_the_camera_path(video):
    with open_camera(str(video), CaptureOptions(warmup_frames=3, flush_frames=2)) as cam:
        first, second, third = cam.read(), cam.read(), cam.read()
        assert first.shape == (48, 64, 3) and first.dtype == np.uint8
        # warm-up frames 0-2 dropped; then two buffered frames dropped before each later read
        assert [frame_level(f) for f in (first, second, third)] == [3, 6, 9]
        assert cam.frames_read == 10


def test_stream_end_is_a_camera_error(video):
    cam = CaptureSource(video, CaptureOptions(warmup_frames=0, flush_frames=0))
    levels = [frame_level(cam.read()) for _ in range(N_FRAMES)]
    assert levels == list(range(N_FRAMES))
    with pytest.raises(CameraError, match=r"video .*frames\.avi: frame 20 could not be read"):
        cam.read()
    cam.close()
    with pytest.raises(CameraError, match="is closed"):
        cam.read()


def test_camera_that_does_not_open(tmp_path):
    with pytest.raises(CameraError, match=r"cannot open camera 97 \(is it connected"):
        open_camera("97")
    with pytest.raises(CameraError, match="cannot open video .*none.mp4: no such file"):
        open_camera(tmp_path / "none.mp4")
    junk = tmp_path / "junk.avi"
    junk.write_bytes(b"\x00" * 256)
    with pytest.raises(CameraError, match="cannot open video .*junk.avi"):
        open_camera(junk)


def test_image_files(tmp_path):
    img = np.zeros((30, 40, 3), np.uint8)
    img[:, :20] = (0, 0, 255)
    png = tmp_path / "pic.png"
    cv2.imwrite(str(png), img)
    got = read_image(png)
    assert got.shape == (30, 40, 3) and tuple(got[5, 5]) == (0, 0, 255)
    src = open_source(png)
    assert isinstance(src, ImageFileSource)
    a = src.read()
    a[:] = 0
    assert src.read()[5, 5, 2] == 255  # every read is a fresh copy
    gray = tmp_path / "gray.png"
    cv2.imwrite(str(gray), np.full((10, 10), 77, np.uint8))
    assert read_image(gray).shape == (10, 10, 3)


def test_image_errors_are_one_line(tmp_path):
    fake = tmp_path / "fake.png"
    fake.write_bytes(b"GIF89a not really")
    for path, why in [(fake, "OpenCV cannot decode '.png' files"), (tmp_path / "missing.jpg", "no such file"),
                      (tmp_path, "it is a directory")]:
        with pytest.raises(ImageError) as info:
            read_image(path)
        msg = str(info.value)
        assert msg.startswith(f"cannot read image {path}: ") and why in msg and "\n" not in msg
    empty = tmp_path / "empty.jpg"
    empty.write_bytes(b"")
    with pytest.raises(ImageError, match="the file is empty"):
        open_source(empty)


def test_open_source_dispatch(video, tmp_path):
    src = open_source(video, CaptureOptions(warmup_frames=0, flush_frames=0))
    assert isinstance(src, CaptureSource) and frame_level(src.read()) == 0
    src.close()
    with pytest.raises(ValueError, match="expected >= 0"):
        CaptureOptions(flush_frames=-1)
