"""Event ids stay max + 1 when a save reuses the id it remembers, even after someone else wrote an event."""

from __future__ import annotations

from annotations import corrections
from store import Store


def _ids(store: Store) -> list[int]:
    return [r[0] for r in store.sql("SELECT event_id FROM annotation_event ORDER BY event_id").rows]


def test_saves_number_events_consecutively(store: Store) -> None:
    """Edits, accepts, an undo and a bulk review in a row: ids 1..n, each state's revision its event's id."""
    qa = [r["qa_id"] for r in store.page(limit=4).rows]
    s = corrections.edit(store, qa[0], author="a", base_revision=0, explanation="No, it slid.")
    assert s.revision == 1
    s = corrections.undo(store, qa[0], author="a", base_revision=s.revision)
    assert s.revision == 2
    assert corrections.accept(store, qa[1], author="a", base_revision=0).revision == 3
    bulk = corrections.bulk_review(store, qa[2:], action="reject", author="a")
    assert [e.event_id for e in bulk] == [4, 5]
    assert _ids(store) == [1, 2, 3, 4, 5] and store.revision() == 5


def test_an_event_written_elsewhere_does_not_break_the_next_save(store: Store) -> None:
    """An event appended behind corrections' back takes the remembered id: the save rolls back, rereads, lands."""
    qa = [r["qa_id"] for r in store.page(limit=2).rows]
    first = corrections.edit(store, qa[0], author="a", base_revision=0, explanation="No, it slid.")
    assert first.revision == 1
    with store.transaction() as cur:  # e.g. a script of the user's own
        cur.execute("INSERT INTO annotation_event (event_id, qa_id, author, created_at, base_revision, action, "
                    "new_status) VALUES (2, ?, 'script', now()::TIMESTAMP, 0, 'accept', 'accepted')", [qa[1]])
    second = corrections.edit(store, qa[0], author="a", base_revision=1, explanation="No, it slipped.")
    assert second.revision == 3
    assert _ids(store) == [1, 2, 3]
    assert corrections.get_label(store, qa[0]).explanation == "No, it slipped."
    assert [e.event_id for e in corrections.history(store, qa[0])] == [1, 3]


def test_a_refused_save_leaves_the_numbering_intact(store: Store) -> None:
    """A stale revision is refused and writes nothing; the next save gets the next id."""
    qa = store.page(limit=1).rows[0]["qa_id"]
    corrections.edit(store, qa, author="a", base_revision=0, explanation="No, it slid.")
    try:
        corrections.edit(store, qa, author="b", base_revision=0, explanation="No.")
    except corrections.ConflictError:
        pass
    else:
        raise AssertionError("a stale base revision was accepted")
    assert corrections.edit(store, qa, author="a", base_revision=1, explanation="No, it fell.").revision == 2
    assert _ids(store) == [1, 2]
