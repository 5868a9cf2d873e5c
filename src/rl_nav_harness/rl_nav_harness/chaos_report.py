"""chaos's accounting (chaos.py runs the kills): what each cycle lost against what was in
flight, the run's criteria, and the markdown table of the report."""

from __future__ import annotations

VICTIMS = ('sim', 'agent', 'trainer', 'recorder')


def cycle_losses(cycles: list[dict], log: list, slack: int):
    """Into each cycle's record (log: the watch's stats log; slack: what may be in transit
    anyway). Per cycle, from the last report before its kill to the last report before the
    next kill: transitions lost as the trainer counts them (its sequence-gap counter,
    checkpointed with each publisher's last number, so a resumed trainer counts what it
    missed since its checkpoint), the bound they must stay within, and, as a cross-check,
    sent (counted here) minus received (reported)."""
    starts = [c['_window'][0] for c in cycles]
    for k, record in enumerate(cycles):
        start_index, sent_at_kill = record.pop('_window')
        end_index = (cycles[k + 1]['_window'][0] if k + 1 < len(cycles) else len(log))
        if start_index == 0 or end_index <= start_index:
            record.update(lost=None, lost_bound=None, lost_within_bound=False)
            continue
        _, sent0, got0, first = log[start_index - 1]
        _, sent1, got1, last = log[end_index - 1]
        # what this kill cost: the count's growth over the window (a resumed trainer
        # counts on from its checkpoint, so this is what it missed since then, less
        # what the killed one had already counted)
        lost = int(last.transitions_lost - first.transitions_lost)
        if record['process'] == 'trainer':
            ckpt = record.get('checkpoint', {})
            # in flight: what the old trainer took after its checkpoint (gone with its
            # buffer; estimated from its last report and what was sent since), what
            # agents sent before the new one reported, and the reports' lag
            after = max(got0 + (sent_at_kill - sent0) - ckpt['env_steps'], 0) \
                if ckpt.get('loads') else 0
            record['received_after_checkpoint'] = after
            # and what the killed trainer had not yet taken from its queue at its last
            # report (it takes transitions up to max_intake_lag behind): sent here less
            # received there, above the smallest such shortfall since the cycle before
            # (what it never took: sent before it matched, or missed here)
            since = starts[k - 1] if k else 0
            shortfalls = [s - g for _, s, g, _ in log[since:start_index]]
            queued = max(sent0 - got0 - min(shortfalls), 0) if shortfalls else 0
            record['queued_at_last_report'] = queued
            bound = after + queued + (record['sent_before_first_report'] or 0) + slack
            got0, sent0 = ckpt.get('env_steps', got0), sent_at_kill - after
        else:
            bound = 0          # in flight at a simulator, agent or recorder kill: none
        record.update(lost=lost, lost_bound=int(bound), lost_within_bound=lost <= bound,
                      sent_minus_received=int((sent1 - sent0) - (got1 - got0)))


def run_criteria(cycles: list[dict], w, splits: list[dict], final: dict, unplanned: list,
                 codes: dict) -> dict:
    """Every criterion of a chaos run (chaos_report.json's `criteria`), from the cycles
    (with their losses), the watch of the run, the bag splits and the final checkpoint."""
    trainer_kills = [c for c in cycles if c['process'] == 'trainer']
    criteria = {
        'every_process_hit': {c['process'] for c in cycles} == set(VICTIMS)
        or len(cycles) < len(VICTIMS),
        'every_cycle_recovered': bool(cycles) and all(c['recovered'] for c in cycles),
        'checkpoint_always_loads': all(c['checkpoint']['loads'] for c in trainer_kills)
        and final['loads'],
        'trainer_resumed_from_it': all(
            c.get('resumed_gradient_steps', -1) >= c['checkpoint'].get('updates', 0)
            for c in trainer_kills),
        'sigterm_exits_cleanly': all(
            c['exit_code'] == 0 and c.get('checkpoint_current', True)
            and not c.get('cut_short') for c in cycles if c['signal'] == 'SIGTERM'),
        'finished_splits_readable_at_each_kill': all(
            c['finished_splits_readable'] for c in cycles if c['process'] == 'recorder'),
        'losses_within_in_flight': all(c['lost_within_bound'] for c in cycles),
        # DDS lost nothing in transit, and the trainer lost nothing but at its own kills
        'no_sequence_gap': w.gaps == 0,
        'losses_only_at_trainer_kills': w.stats is not None and (
            w.stats.transitions_lost == sum(c['lost'] or 0 for c in trainer_kills)),
        'finished_splits_readable': bool(splits) and all(
            s['readable'] or s.get('set_aside') for s in splits),
        'no_unplanned_exit': not unplanned,
        'clean_final_stop': bool(codes) and all(c == 0 for c in codes.values())}
    return criteria


def markdown(report: dict) -> str:
    lines = ['| cycle | at (s) | process | signal | exit | recovery (s) | lost | bound | '
             'sent - received |', '|---:|---:|---|---|---:|---:|---:|---:|---:|']
    for c in report['cycles']:
        lines.append(f"| {c['cycle']} | {c['t']:.0f} | {c['process']} | {c['signal']} | "
                     f"{c['exit_code']} | {c['recovery_s'] if c['recovered'] else 'no'} | "
                     f"{c['lost']} | {c['lost_bound']} | {c.get('sent_minus_received')} |")
    lines += ['', '| criterion | held |', '|---|---|']
    lines += [f"| {k.replace('_', ' ')} | {'yes' if v else 'NO'} |"
              for k, v in report['criteria'].items()]
    return '\n'.join(lines) + '\n'
