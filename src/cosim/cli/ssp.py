"""`cosim export-ssp FILE [--variant V] [-o OUT.ssp]`: a scenario variant as SSP 1.0.

Writes ``SystemStructure.ssd`` and the FMUs (built as for ``backend: fmu``) into one
archive that libcosim, fmpy and other SSP tools read (see :mod:`cosim.ssp.export`);
``cosim run OUT.ssp`` runs it again. Without ``--variant`` the first variant is
exported; initial links are resolved to values (printed).
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["register", "run"]


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "export-ssp", help="write a scenario variant as an SSP 1.0 archive (.ssp)",
        description="Write one variant of a scenario as an SSP 1.0 archive: "
                    "SystemStructure.ssd (components, typed connectors, connections, "
                    "parameter values, experiment, step size) and the FMUs in resources/.")
    parser.add_argument("scenario", type=Path, metavar="FILE", help="scenario YAML file")
    parser.add_argument("--variant", default=None, metavar="V",
                        help="the variant to export (default: the first)")
    parser.add_argument("-o", "--out", type=Path, default=None, metavar="OUT.ssp",
                        help="output file (default: NAME_VARIANT.ssp here)")
    parser.set_defaults(func=run)


def run(args) -> int:
    from cosim.scenario import load_scenario
    from cosim.ssp import export_ssp
    from cosim.ssp.export import resolved_initial_links

    scenario = load_scenario(args.scenario)
    path = export_ssp(scenario, args.variant, args.out)
    for line in resolved_initial_links(path):
        print(f"initial link resolved at export: {line}")
    print(f"wrote {path}")
    return 0
