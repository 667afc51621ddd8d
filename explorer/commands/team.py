"""CLI verbs for team curation: ``users``, ``assign``, ``agreement``, ``adjudicate``.

Each verb is a thin function over :mod:`annotations.users`, :mod:`annotations.assignments` and
:mod:`annotations.agreement`; each opens the store with :func:`explorer.commands.errors.open_store`.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from explorer.commands.errors import UserError, default_author, open_verb_store


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("root", metavar="ROOT", type=Path, help="dataset root folder")
    p.add_argument("--store", metavar="PATH", help="store file (default ROOT/store.duckdb)")


# ------------------------------------------------------------------------------------------- users

def _users_add(args: argparse.Namespace) -> int:
    """Add a user; print their token once (it is not stored, only its SHA-256)."""
    from annotations import users

    with open_verb_store(args) as store:
        user, token = users.add_user(store, args.name, role=args.role, created_by=default_author())
    print(f"token for {user.name} ({user.role}): {token}", flush=True)
    print(f"failatlas: give {user.name} this token now: it is not shown again (the store keeps only its "
          "SHA-256); they sign in at the address `failatlas serve` prints, with ?token=THEIR_TOKEN",
          file=sys.stderr)
    return 0


def _users_list(args: argparse.Namespace) -> int:
    """List the users: name, role, when and by whom they were added (never tokens)."""
    from annotations import users

    with open_verb_store(args) as store:
        rows = users.list_users(store)
    if args.json:
        print(json.dumps([{"name": u.name, "role": u.role, "created_at": u.created_at.isoformat(),
                           "created_by": u.created_by} for u in rows]))
        return 0
    if not rows:
        print("no users (the explorer serves this machine only, with one random token)", file=sys.stderr)
    for u in rows:
        print(f"{u.name}\t{u.role}\t{u.created_at:%Y-%m-%d %H:%M:%S}\t{u.created_by or ''}")
    return 0


def _users_remove(args: argparse.Namespace) -> int:
    """Remove a user: their token stops working; their events stay in the log."""
    from annotations import users

    with open_verb_store(args) as store:
        users.remove_user(store, args.name)
    print(f"removed user {args.name}", file=sys.stderr)
    return 0


# ------------------------------------------------------------------------------------------ assign

def _assign(args: argparse.Namespace) -> int:
    """Make a batch of per-user queues (``--name``), or print the progress of every batch (``--status``)."""
    from annotations import assignments

    if args.status:
        with open_verb_store(args) as store:
            rows = assignments.status(store, batch=args.name)
        if args.json:
            print(json.dumps([r.to_json() for r in rows]))
            return 0
        if not rows:
            print("no assignment batches; make one with `failatlas assign ROOT --name B --where SQL --to a,b`",
                  file=sys.stderr)
        for r in rows:
            print(f"{r.batch}\t{r.user}\tassigned {r.assigned}\tdone {r.done}\tremaining {r.remaining}")
        return 0
    missing = [flag for flag, value in (("--name", args.name), ("--where", args.where), ("--to", args.to))
               if not value]
    if missing:
        raise UserError(f"assign needs {', '.join(missing)} (or --status to see the batches)")
    names = [t.strip() for t in args.to.split(",") if t.strip()]
    with open_verb_store(args) as store:
        batch = assignments.create_batch(store, args.name, where=args.where, users=names, overlap=args.overlap,
                                         limit=args.limit, created_by=default_author())
    if args.json:
        print(json.dumps(batch.to_json()))
        return 0
    per_user = ", ".join(f"{u} {n}" for u, n in batch.per_user.items())
    print(f"batch {batch.name}: {batch.pairs} QA pairs, each to {batch.overlap} of {len(batch.users)} annotators "
          f"({per_user})")
    return 0


# --------------------------------------------------------------------------------------- agreement

def _agreement(args: argparse.Namespace) -> int:
    """Agreement between the annotators of a batch: kappa and alpha on label and failure type, ROUGE-L."""
    from annotations import agreement

    with open_verb_store(args) as store:
        report = agreement.batch_agreement(store, args.batch)
        path = Path(args.report) if args.report else Path(args.root) / "reports" / f"agreement_{args.batch}.md"
        agreement.write_report(report, path)
    if args.json:
        print(json.dumps(report, sort_keys=True))
    else:
        print(agreement.summary(report))
    print(f"report: {path}", file=sys.stderr)
    return 0


# -------------------------------------------------------------------------------------- adjudicate

def _adjudicate(args: argparse.Namespace) -> int:
    """List a batch's disagreements, or settle one pair (reviewer or admin)."""
    from annotations import agreement, corrections, users

    with open_verb_store(args) as store:
        if args.qa_id is None:
            if not args.batch:
                raise UserError("give --batch B to list its disagreements, or a QA_ID to settle")
            items = agreement.disagreements(store, args.batch)
            if args.json:
                print(json.dumps([d.to_json() for d in items], ensure_ascii=False))
                return 0
            for d in items:
                settled = "adjudicated" if d.adjudicated else "open"
                print(f"{d.qa_id}\t{settled}")
                for v in d.versions:
                    print(f"  {v.user}\t{v.label}\t{v.failure_type}\t{v.explanation}")
            print(f"{len(items)} disagreement(s), {sum(1 for d in items if not d.adjudicated)} open",
                  file=sys.stderr)
            return 0
        if not args.author:
            raise UserError("--author NAME is required: a user with the role reviewer or admin")
        author = users.get_user(store, args.author)
        if author is None:
            raise UserError(f"no user {args.author!r}; `failatlas users ROOT list` shows them")
        if args.pick:
            version = agreement.version_of(store, args.qa_id, args.pick, batch=args.batch)
            values = {"label": version.label, "failure_type": version.failure_type,
                      "explanation": version.explanation}
            note = f"adjudication: picked {args.pick}'s version (batch {version.batch})"
        else:
            current = corrections.get_label(store, args.qa_id)
            values = {"label": args.label or current.label, "failure_type": args.failure_type or current.failure_type,
                      "explanation": args.explanation if args.explanation is not None else current.explanation}
            if args.label is None and args.failure_type is None and args.explanation is None:
                raise UserError("give --pick USER, or the settled --label / --failure-type / --explanation")
            note = "adjudication: merged version"
        state = corrections.adjudicate(store, args.qa_id, author=author.name, role=author.role,
                                       note=args.note or note, **values)
    print(json.dumps({"qa_id": state.qa_id, "label": state.label, "failure_type": state.failure_type,
                      "explanation": state.explanation, "status": state.status, "revision": state.revision},
                     ensure_ascii=False))
    return 0


# ---------------------------------------------------------------------------------------- register

def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``users``, ``assign``, ``agreement`` and ``adjudicate`` verbs."""
    from annotations.text import FAILURE_TYPES
    from annotations.users import ROLES

    p = subparsers.add_parser("users", help="add, list or remove the users who sign in to the explorer",
                              usage="failatlas users ROOT [--store PATH] {add NAME --role ROLE | list | remove NAME}")
    _common(p)
    sub = p.add_subparsers(dest="users_action", metavar="<add|list|remove>")
    sub.required = True
    q = sub.add_parser("add", help="add a user and print their token once", description=_users_add.__doc__)
    q.add_argument("name", metavar="NAME")
    q.add_argument("--role", required=True, choices=ROLES)
    q.set_defaults(func=_users_add)
    q = sub.add_parser("list", help="names, roles and creation times (never tokens)", description=_users_list.__doc__)
    q.add_argument("--json", action="store_true")
    q.set_defaults(func=_users_list)
    q = sub.add_parser("remove", help="remove a user (their token stops working)", description=_users_remove.__doc__)
    q.add_argument("name", metavar="NAME")
    q.set_defaults(func=_users_remove)

    p = subparsers.add_parser("assign", help="hand QA pairs to annotators (per-user queues with overlap)",
                              description=_assign.__doc__)
    _common(p)
    p.add_argument("--name", metavar="B", help="batch name")
    p.add_argument("--where", metavar="SQL", help="filter over qa_effective's columns, e.g. \"task = 'pick_and_lift'\"")
    p.add_argument("--to", metavar="A,B", help="annotators (users of the store)")
    p.add_argument("--overlap", type=int, default=1, help="annotators per pair (default 1)")
    p.add_argument("--limit", type=int, default=None, metavar="N", help="at most N pairs")
    p.add_argument("--status", action="store_true", help="per batch and user: assigned, done, remaining")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=_assign)

    p = subparsers.add_parser("agreement", help="inter-annotator agreement of a batch (kappa, alpha, ROUGE-L)",
                              description=_agreement.__doc__)
    _common(p)
    p.add_argument("--batch", required=True, metavar="B")
    p.add_argument("--json", action="store_true", help="print the figures as one JSON object")
    p.add_argument("--report", metavar="PATH", help="Markdown report (default ROOT/reports/agreement_B.md)")
    p.set_defaults(func=_agreement)

    p = subparsers.add_parser("adjudicate", help="list a batch's disagreements, or settle one (reviewer)",
                              description=_adjudicate.__doc__)
    _common(p)
    p.add_argument("qa_id", metavar="QA_ID", nargs="?", help="the pair to settle (omit to list)")
    p.add_argument("--batch", metavar="B", help="the batch (listing; or whose versions --pick reads)")
    p.add_argument("--list", action="store_true", help="list the disagreements (the default without QA_ID)")
    p.add_argument("--json", action="store_true")
    p.add_argument("--pick", metavar="USER", help="settle with this annotator's version")
    p.add_argument("--label", choices=("yes", "no"))
    p.add_argument("--failure-type", choices=FAILURE_TYPES)
    p.add_argument("--explanation")
    p.add_argument("--note")
    p.add_argument("--author", metavar="NAME", help="the reviewer (a user with the role reviewer or admin)")
    p.set_defaults(func=_adjudicate)
