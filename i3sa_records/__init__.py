"""The words of what i3sa records, and their one reader.

It sits below every package (it imports nothing of i3sa), so the runner that writes records, the database that
keeps them, and the queries, the operator app, the analysis and the crash recovery that read them back all spell
them the same way: `event_kinds.EventKind` (what happened), `states` (where a stored trial or session is) and
`events` (an event as stored in a database row or carried in a bag's `/i3sa/events`, read one way).
"""
