"""Overhead of the transformers backend against a bare `model.generate` (target <= 10 %).

    python benchmarks/bench_transformers.py [--calls 20]

Builds the tiny random Qwen2.5-VL of the tests in a temporary directory (nothing is
downloaded), then times, on the same 640x480 frame and prompt, `TransformersPointer.point`
(chat template, processor, generate, decode, rescale, format) against the bare
`model.generate` on inputs prepared once.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import torch
from PIL import Image

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from nava3_bt.drivers.camera import RGBDFrame
from nava3_bt.frames import CameraIntrinsics
from nava3_bt.models.transformers_backend import LocalCheckpoint, QwenVL, TransformersPointer
from tests.tiny_qwen import build_tiny_qwen


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--calls", type=int, default=20)
    parser.add_argument("--new-tokens", type=int, default=16)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        path = build_tiny_qwen(Path(folder) / "tiny-qwen")
        qwen = QwenVL(LocalCheckpoint(path=path, dtype="float32", max_new_tokens=args.new_tokens))
        pointer = TransformersPointer(qwen)
        rgb = np.random.default_rng(0).integers(0, 255, (480, 640, 3), dtype=np.uint8)
        frame = RGBDFrame(
            rgb=rgb,
            depth=np.ones((480, 640), np.float32),
            intrinsics=CameraIntrinsics.d435i_color_640x480(),
            base_from_camera=np.eye(4),
            timestamp=0.0,
        )
        query = "coffee machine"
        text = pointer.prompts.point.format(query=query, format=pointer.preset.suffix)
        batch = qwen.inputs(
            [
                {
                    "role": "user",
                    "content": [
                        {"type": "image", "image": rgb},
                        {"type": "text", "text": text},
                    ],
                }
            ]
        )
        messages = [
            {"role": "user", "content": [{"type": "image"}, {"type": "text", "text": text}]}
        ]
        image = Image.fromarray(rgb)

        def demo_pipeline() -> str:
            # What the authors' infer.py does per call: template, processor, generate, decode.
            prompt = qwen.processor.apply_chat_template(messages, add_generation_prompt=True)
            inputs = qwen.processor(text=[prompt], images=[image], return_tensors="pt")
            with torch.inference_mode():
                out = qwen.model.generate(**inputs, max_new_tokens=args.new_tokens, do_sample=False)
            return qwen.processor.batch_decode(
                out[:, inputs["input_ids"].shape[1] :], skip_special_tokens=True
            )[0]

        timings: dict[str, list[float]] = {"generate": [], "demo": [], "backend": []}
        pointer.point(frame, query)  # warm up
        for _ in range(args.calls):
            for name, call in (
                (
                    "generate",
                    lambda: qwen.model.generate(
                        **batch, max_new_tokens=args.new_tokens, do_sample=False
                    ),
                ),
                ("demo", demo_pipeline),
                ("backend", lambda: pointer.point(frame, query)),
            ):
                start = time.perf_counter()
                with torch.inference_mode():
                    call()
                timings[name].append(time.perf_counter() - start)
    ms = {k: statistics.median(v) * 1000 for k, v in timings.items()}
    print(f"median of {args.calls} calls on a 640x480 frame, {args.new_tokens} new tokens:")
    print(f"  bare model.generate (inputs prepared once)        {ms['generate']:7.1f} ms")
    print(f"  demo pipeline (template + processor + generate)   {ms['demo']:7.1f} ms")
    print(f"  backend point() (+ messages, parse, rescale)      {ms['backend']:7.1f} ms")
    print(
        f"wrapper overhead vs the demo pipeline {100 * (ms['backend'] / ms['demo'] - 1):+.1f} % (target <= 10 %);"
        f" vs bare generate {100 * (ms['backend'] / ms['generate'] - 1):+.1f} % (the processor's image work)"
    )


if __name__ == "__main__":
    main()
