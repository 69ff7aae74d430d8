"""`nava3 reason`: the global policy alone: instruction -> target object, query, ranked regions."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from nava3_bt.errors import UserError
from nava3_bt.models.interfaces import RegionOption


def add_reason_command(subparsers: argparse._SubParsersAction) -> None:
    reason = subparsers.add_parser(
        "reason",
        help="ask the offline Reasoning-VLM what to find for an instruction and where",
        description="Run the global policy's reasoning alone: which object fulfils the instruction, the "
        "pointing query (with the instruction's spatial qualifiers), and the regions ranked by how likely "
        "they hold it. The models load once, so --batch handles hundreds of instructions quickly.",
    )
    source = reason.add_mutually_exclusive_group(required=True)
    source.add_argument("--instruction", metavar="TEXT", help="one instruction")
    source.add_argument(
        "--batch",
        type=Path,
        metavar="FILE.jsonl",
        help='instructions, one per line: {"instruction": "..."} or a JSON string',
    )
    places = reason.add_mutually_exclusive_group()
    places.add_argument(
        "--world", metavar="WORLD", help="rank this world's labelled rooms and regions"
    )
    places.add_argument("--regions", metavar="A,B,...", help="rank these region labels")
    vocabulary = reason.add_mutually_exclusive_group()
    vocabulary.add_argument(
        "--objects",
        metavar="A,B,...",
        help="the objects the scene holds: the answer is one of these names",
    )
    vocabulary.add_argument(
        "--objects-file", type=Path, metavar="FILE", help="the same, one name per line"
    )
    reason.add_argument(
        "--json", action="store_true", help="one JSON object per instruction, in input order"
    )
    reason.set_defaults(handler=reason_command)


def _instructions(args: argparse.Namespace) -> list[str]:
    if args.instruction is not None:
        return [args.instruction]
    try:
        lines = args.batch.read_text(encoding="utf-8").splitlines()
    except OSError as exc:
        raise UserError(f"{args.batch}: cannot read ({exc.strerror or exc})") from None
    out = []
    for number, line in enumerate(lines, start=1):
        if not line.strip():
            continue
        try:
            item = json.loads(line)
        except json.JSONDecodeError as exc:
            raise UserError(f"{args.batch}:{number}: not JSON ({exc.msg})") from None
        text = item.get("instruction") if isinstance(item, dict) else item
        if not isinstance(text, str):
            raise UserError(
                f'{args.batch}:{number}: expected {{"instruction": "..."}} or a JSON string'
            )
        out.append(text)
    return out


def _regions(args: argparse.Namespace) -> list[RegionOption]:
    if args.world:
        from nava3_bt.sim_stubs.world_file import load_world
        from nava3_bt.sim_stubs.world_map import labelled_regions

        return [
            RegionOption(r.label, r.level, r.polygon, r.room)
            for r in labelled_regions(load_world(args.world))
        ]
    if args.regions:
        return [
            RegionOption(label.strip(), "room", ())
            for label in args.regions.split(",")
            if label.strip()
        ]
    return []


def _vocabulary(args: argparse.Namespace) -> list[str] | None:
    if args.objects:
        names = [n.strip() for n in args.objects.split(",") if n.strip()]
    elif args.objects_file:
        try:
            text = args.objects_file.read_text(encoding="utf-8")
        except OSError as exc:
            raise UserError(f"{args.objects_file}: cannot read ({exc.strerror or exc})") from None
        names = [n.strip() for n in text.splitlines() if n.strip() and not n.startswith("#")]
    else:
        return None
    if not names:
        raise UserError("the object list is empty")
    return names


def reason_command(args: argparse.Namespace) -> int:
    from nava3_bt.models.named_place import named_place
    from nava3_bt.models.offline_reasoner import OfflineReasoner, UnknownInstruction
    from nava3_bt.models.sentence_embeddings import shared_embedder

    instructions = _instructions(args)
    regions = _regions(args)
    reasoner = OfflineReasoner(embedder=shared_embedder(), vocabulary=_vocabulary(args))
    failures = 0
    for text in instructions:
        try:
            goal = reasoner.infer_goal(text, regions, None)
            result = {
                "instruction": text,
                "target_object": goal.target_object,
                "query": goal.query,
                "regions": list(goal.ranked_regions),
                # The one region the instruction puts the target in: a mission drops
                # detections outside it ("" for anywhere).
                "within": named_place(text, regions),
                "rationale": goal.rationale,
                "confidence": goal.confidence,
                # What drove the choice: each top candidate's score and the parts of it.
                "candidates": reasoner.explain(text, regions),
            }
        except UnknownInstruction as exc:
            failures += 1
            result = {
                "instruction": text,
                "target_object": None,
                "query": None,
                "regions": [],
                "within": "",
                "rationale": "",
                "confidence": 0.0,
                "candidates": [],
                "error": str(exc),
            }
        if args.json:
            print(json.dumps(result), flush=True)
        elif result["target_object"] is None:
            print(f"{text!r}: {result['error']}", file=sys.stderr)
        else:
            print(
                f"{text!r} -> {result['target_object']} (query {result['query']!r}, confidence "
                f"{result['confidence']:.2f}); regions: "
                f"{', '.join(result['regions']) or '-'}"
                + (f"; only within {result['within']}" if result["within"] else "")
                + f"\n  {result['rationale']}\n  candidates: "
                + ", ".join(f"{c['object']} {c['probability']:.2f}" for c in result["candidates"])
            )
    if args.instruction is not None and failures:
        return 1
    return 0
