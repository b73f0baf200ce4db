"""``replay.py --frames DIR``: PNG frames from PyBullet's CPU renderer
(TinyRenderer: no display, no GPU) from one fixed overview camera, and a
contact sheet of the whole plan.
"""

import math
import os

import numpy as np
import pybullet as p
from PIL import Image, ImageDraw, ImageFont

WIDTH, HEIGHT = 640, 480
SHEET_COLUMNS = 3


def overview_camera(world):
    """A view and projection matrix that frame the scene from the south-west, above."""
    (x0, y0), (x1, y1) = world.bounds()
    target = [(x0 + x1) / 2, (y0 + y1) / 2 - 0.04 * (y1 - y0), 0.0]
    # The vertical field of view has to hold the scene's depth (y, foreshortened
    # by the pitch) and the horizontal one its width (x).
    fov = 45.0
    half = math.tan(math.radians(fov / 2))
    need = max(0.5 * (x1 - x0) / (WIDTH / HEIGHT), 0.5 * (y1 - y0) * 0.9, 0.5)
    distance = 1.2 * need / half
    view = p.computeViewMatrixFromYawPitchRoll(
        cameraTargetPosition=target, distance=distance, yaw=0.0, pitch=-64.0, roll=0.0,
        upAxisIndex=2, physicsClientId=world.client)
    proj = p.computeProjectionMatrixFOV(fov=fov, aspect=WIDTH / HEIGHT, nearVal=0.1,
                                        farVal=distance * 3, physicsClientId=world.client)
    return view, proj


def frame(world, view, proj):
    """The current state as an RGB image."""
    _, _, rgba, _, _ = p.getCameraImage(
        WIDTH, HEIGHT, viewMatrix=view, projectionMatrix=proj, renderer=p.ER_TINY_RENDERER,
        shadow=0, lightDirection=[0.4, -0.6, 1.0], physicsClientId=world.client)
    rgba = np.asarray(rgba, dtype=np.uint8).reshape(HEIGHT, WIDTH, 4)
    return Image.fromarray(rgba[:, :, :3], "RGB")


def _font(size):
    try:
        return ImageFont.load_default(size=size)
    except TypeError:  # Pillow without FreeType sizes
        return ImageFont.load_default()


def _label(img, text, size=22):
    draw = ImageDraw.Draw(img)
    font = _font(size)
    box = draw.textbbox((0, 0), text, font=font)
    w, h = box[2] - box[0], box[3] - box[1]
    draw.rectangle([6, 6, 18 + w, 18 + h], fill=(255, 255, 255))
    draw.text((12 - box[0], 12 - box[1]), text, fill=(0, 0, 0), font=font)
    return img


def render(world, out_dir, every, sheet_frames=12, progress=None):
    """Writes ``frame_NNNNNN.png`` every ``every`` samples (and the last one)
    into ``out_dir``, and ``contact_sheet.png``: up to ``sheet_frames`` of them,
    evenly spread over the plan, in a grid with the time on each. Returns the
    sheet's path."""
    os.makedirs(out_dir, exist_ok=True)
    plan = world.plan
    view, proj = overview_camera(world)
    ks = list(range(0, len(plan.times), every))
    if ks[-1] != len(plan.times) - 1:
        ks.append(len(plan.times) - 1)
    written = []  # (k, unlabelled thumbnail)
    tw, th = WIDTH * 2 // 3, HEIGHT * 2 // 3
    for i, k in enumerate(ks):
        world.show(k)
        img = frame(world, view, proj)
        written.append((k, img.resize((tw, th), Image.LANCZOS)))
        _label(img, f"t = {plan.times[k]:.1f} s").save(
            os.path.join(out_dir, f"frame_{k:06d}.png"), optimize=True)
        if progress is not None:
            progress(i + 1, len(ks))
    n = min(sheet_frames, len(written))
    picks = [written[round(i * (len(written) - 1) / max(n - 1, 1))] for i in range(n)]
    cols = min(SHEET_COLUMNS, n)
    rows = math.ceil(n / cols)
    sheet = Image.new("RGB", (cols * tw, rows * th), (255, 255, 255))
    for i, (k, thumb) in enumerate(picks):
        _label(thumb, f"t = {plan.times[k]:.1f} s", size=16)
        sheet.paste(thumb, ((i % cols) * tw, (i // cols) * th))
    path = os.path.join(out_dir, "contact_sheet.png")
    sheet.save(path, optimize=True)
    return path
