"""``mrrotor reproduce``: the reference paper's figures."""

from __future__ import annotations

from ._common import EXIT_OK, _out_dir, _targets, common, opt

NAME = "reproduce"
HELP = "reproduce a figure of the reference paper (section 6)"
OPTIONS = [
    opt(
        "target",
        choices=["fig6", "fig7", "fig9", "fig10", "fig11", "fig13", "fig14", "all"],
        help="figure to reproduce, or all",
    ),
    opt(
        "--film",
        choices=["short", "finite"],
        default="short",
        help="film model of the journal bearings: the paper's short bearings, or finite-length "
        "films of the same geometry (files suffixed _finite)",
    ),
    *common(quick="reduced runs (fewer points, shorter records)"),
]


def run(args) -> int:
    import json

    from ..plots.reproduce import reproduce

    out = _out_dir(args.out)
    (merit_file,) = _targets(out, "figures_of_merit.json")
    results = reproduce(args.target, out, quick=args.quick, film=args.film)
    for target, merit in results.items():
        print(f"== {target} ({merit['seconds']:.1f} s)")
        for k, v in merit.items():
            if k not in ("seconds", "caveats"):
                print(f"  {k}: {json.dumps(v, default=float)}")
        for note in merit.get("caveats", []):
            print(f"  note: {note}")
    merit_file.write_text(json.dumps(results, indent=1, default=float))
    print(f"wrote the figures and their data to {out}/ ({merit_file.name})")
    return EXIT_OK
