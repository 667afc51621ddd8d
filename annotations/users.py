"""Who may curate: the store's users, their roles, their tokens, and what each role may do.

A user has a name, a role and a secret token. The token is shown once, when the user is added;
the store keeps only its SHA-256 digest (hex), and :func:`authenticate` hashes the token it is
given and compares digests with :func:`hmac.compare_digest`, against every user (so the time it
takes does not depend on which user, if any, matched).

Roles, from least to most:

- ``viewer``: browses; every write is refused.
- ``annotator``: edits labels (``edit``, ``annotate``, ``undo``).
- ``reviewer``: also accepts, rejects and adjudicates.
- ``admin``: everything a reviewer may do (and imports).

:func:`check_action` is the one place that says which role may write which event action;
:mod:`annotations.corrections` calls it for every write that names a role.
"""

from __future__ import annotations

import hashlib
import hmac
import re
import secrets
from collections.abc import Callable
from dataclasses import dataclass
from datetime import UTC, datetime

from annotations.events import AnnotationError
from store.protocols import StoreLike

__all__ = [
    "ROLES", "PermissionDenied", "User", "UserError", "add_user", "authenticate", "can_adjudicate", "can_edit",
    "can_review", "check_action", "get_user", "has_users", "list_users", "match_digest", "new_token", "remove_user", "token_digest", "user_lookup",
]

VIEWER, ANNOTATOR, REVIEWER, ADMIN = "viewer", "annotator", "reviewer", "admin"
ROLES: tuple[str, ...] = (VIEWER, ANNOTATOR, REVIEWER, ADMIN)
EDITORS = frozenset({ANNOTATOR, REVIEWER, ADMIN})
REVIEWERS = frozenset({REVIEWER, ADMIN})

# The roles that may write each event action.
ACTION_ROLES: dict[str, frozenset[str]] = {
    "edit": EDITORS, "annotate": EDITORS, "undo": EDITORS,
    "accept": REVIEWERS, "reject": REVIEWERS, "adjudicate": REVIEWERS,
    "import": frozenset({ADMIN}),
}

_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]{0,63}$")


class UserError(AnnotationError):
    """A user that cannot be added or removed (bad name or role, a duplicate, an unknown user)."""


class PermissionDenied(AnnotationError):
    """A write the signed-in user's role does not allow; nothing is written."""


@dataclass(frozen=True)
class User:
    """One user of the store (never holds the token)."""

    name: str
    role: str
    created_at: datetime
    created_by: str | None

    @property
    def can_edit(self) -> bool:
        """Whether this user may change labels."""
        return can_edit(self.role)

    @property
    def can_review(self) -> bool:
        """Whether this user may accept, reject and adjudicate."""
        return can_review(self.role)


def new_token() -> str:
    """A fresh random token (32 url-safe characters, 192 bits)."""
    return secrets.token_urlsafe(24)


def token_digest(token: str) -> str:
    """The SHA-256 of ``token`` as 64 hex digits (what the store keeps)."""
    return hashlib.sha256(token.encode("utf-8")).hexdigest()


def can_edit(role: str | None) -> bool:
    """Whether ``role`` may edit labels (annotator, reviewer, admin)."""
    return role in EDITORS


def can_review(role: str | None) -> bool:
    """Whether ``role`` may accept and reject (reviewer, admin)."""
    return role in REVIEWERS


def can_adjudicate(role: str | None) -> bool:
    """Whether ``role`` may settle a disagreement between annotators (reviewer, admin)."""
    return role in REVIEWERS


def check_action(role: str | None, action: str, *, who: str | None = None) -> None:
    """Refuse ``action`` unless ``role`` may write it.

    Raises:
        PermissionDenied: the role may not (an unknown role or action may do nothing).
    """
    allowed = ACTION_ROLES.get(action, frozenset())
    if role not in allowed:
        need = " or ".join(r for r in ROLES if r in allowed) or "no role"
        name = f"{who} ({role})" if who else f"a {role or 'signed-out'} user"
        raise PermissionDenied(f"{name} may not {action} labels; that needs the role {need} "
                               "(an admin changes roles with `failatlas users ROOT add`)")


def _check_name(name: str) -> str:
    name = (name or "").strip()
    if not _NAME.match(name):
        raise UserError(f"bad user name {name!r}: 1-64 characters, letters, digits, '.', '_' or '-', "
                        "starting with a letter or digit")
    return name


def _check_role(role: str) -> str:
    if role not in ROLES:
        raise UserError(f"unknown role {role!r}; expected one of {', '.join(ROLES)}")
    return role


def _user(row: tuple) -> User:
    return User(name=row[0], role=row[1], created_at=row[2], created_by=row[3])


def has_users(store: StoreLike) -> bool:
    """Whether the store has at least one user (then the explorer signs everyone in)."""
    with store.cursor() as cur:
        return bool(cur.execute("SELECT count(*) FROM users").fetchall()[0][0])


def list_users(store: StoreLike) -> list[User]:
    """Every user, by name."""
    with store.cursor() as cur:
        rows = cur.execute("SELECT name, role, created_at, created_by FROM users ORDER BY name").fetchall()
    return [_user(r) for r in rows]


def get_user(store: StoreLike, name: str) -> User | None:
    """The user called ``name``, or None."""
    with store.cursor() as cur:
        rows = cur.execute("SELECT name, role, created_at, created_by FROM users WHERE name = ?", [name]).fetchall()
    return _user(rows[0]) if rows else None


def add_user(store: StoreLike, name: str, *, role: str, created_by: str | None = None,
             token: str | None = None, now: datetime | None = None) -> tuple[User, str]:
    """Add a user; returns the user and their token (shown to them once, never stored).

    Args:
        store: An open :class:`store.Store`.
        name: The user's name (what the event log records for their saves).
        role: One of :data:`ROLES`.
        created_by: Who added them (free text, e.g. the operating-system user).
        token: The token to give them (tests); a fresh random one when None.
        now: Creation time (UTC).

    Raises:
        UserError: Bad name or role, or a user of that name exists.
    """
    name, role = _check_name(name), _check_role(role)
    token = token or new_token()
    created = (now or datetime.now(UTC)).replace(tzinfo=None)
    with store.transaction() as cur:
        if cur.execute("SELECT count(*) FROM users WHERE name = ?", [name]).fetchall()[0][0]:
            raise UserError(f"user {name!r} exists; remove them first (`failatlas users ROOT remove {name}`) "
                            "to give them a new token or role")
        cur.execute("INSERT INTO users VALUES (?, ?, ?, ?, ?)", [name, role, token_digest(token), created, created_by])
    return User(name=name, role=role, created_at=created, created_by=created_by), token


def remove_user(store: StoreLike, name: str) -> None:
    """Remove a user: their token stops working (their events stay in the log).

    Raises:
        UserError: There is no such user.
    """
    with store.transaction() as cur:
        if not cur.execute("SELECT count(*) FROM users WHERE name = ?", [name]).fetchall()[0][0]:
            raise UserError(f"no user {name!r}; `failatlas users ROOT list` shows them")
        cur.execute("DELETE FROM users WHERE name = ?", [name])


def authenticate(store: StoreLike, token: str | None) -> User | None:
    """The user whose token is ``token``, or None (every digest is compared, in constant time each)."""
    if not token:
        return None
    with store.cursor() as cur:
        rows = cur.execute("SELECT name, role, created_at, created_by, token_sha256 FROM users").fetchall()
    return match_digest([(_user(r[:4]), r[4]) for r in rows], token)


def match_digest(users: list[tuple[User, str]], token: str) -> User | None:
    """The user of ``users`` (each with its hex digest) whose digest is the token's, or None."""
    presented = token_digest(token).encode("ascii")
    found: User | None = None
    for user, digest in users:
        if hmac.compare_digest(presented, digest.encode("ascii")) and found is None:
            found = user
    return found


def user_lookup(store: StoreLike) -> Callable[[str], User | None]:
    """A function mapping a token to its user, over the users as they are now.

    The explorer's access guard calls it for every request, on the server's event loop: it reads
    the users once here rather than the store per request. The store has one owner at a time,
    so ``failatlas users`` cannot change them while the explorer holds it open.
    """
    with store.cursor() as cur:
        rows = cur.execute("SELECT name, role, created_at, created_by, token_sha256 FROM users").fetchall()
    snapshot = [(_user(r[:4]), r[4]) for r in rows]
    return lambda token: match_digest(snapshot, token) if token else None
