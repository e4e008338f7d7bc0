"""The figure of a one-dimensional numeric study (``fowt-tune batch --plots``): the worst
coupled platform damping ratio of each variant against the one varied numeric field, variants
failing the gate marked."""

from __future__ import annotations

import io
import numbers

#: File name of the figure beside report.md.
FIGURE_NAME = "study_damping.png"
#: Series drawn at most (one per combination of the non-numeric varied fields).
MAX_SERIES = 8


def numeric_field(study):
    """The one varied field whose values are all numbers, or None.

    Parameters
    ----------
    study : fowt_tune.inputs.study.Study

    Returns
    -------
    str or None
        None when no field, or more than one, varies over numbers.
    """
    def numeric(values):
        return all(isinstance(v, numbers.Real) and not isinstance(v, bool) for v in values)

    fields = [k for k, values in study.vary.items() if values and numeric(values)]
    return fields[0] if len(fields) == 1 else None


def study_figure_png(table, study, states):
    """zeta_plt_coupled_min against the study's numeric field, as PNG bytes.

    Parameters
    ----------
    table : pandas.DataFrame
        The listed summary rows (summary.csv).
    study : fowt_tune.inputs.study.Study
    states : dict of str -> str
        ``pass``/``fail``/``invalid`` per variant id
        (:func:`fowt_tune.outputs.study_report.gate_states`).

    Returns
    -------
    bytes or None
        None when the study is not one-dimensional numeric, has more than
        :data:`MAX_SERIES` combinations of its other fields, or no variant has a value.
    """
    from .plots import figure_style, new_figure

    field = numeric_field(study)
    others = [k for k in study.vary if k != field]
    rows = table[table["zeta_plt_coupled_min"].notna()]
    if field is None or rows.empty:
        return None
    groups = list(rows.groupby(others, sort=False)) if others else [((), rows)]
    if len(groups) > MAX_SERIES:
        return None
    from .tables import summary_unit

    with figure_style():
        fig = new_figure()
        ax = fig.add_subplot(1, 1, 1)
        for key, group in groups:
            key = key if isinstance(key, tuple) else (key,)
            group = group.sort_values(field)
            label = ", ".join(f"{k} = {v}" for k, v in zip(others, key)) or None
            ax.plot(group[field], group["zeta_plt_coupled_min"], marker="o",
                            label=label)
            bad = group[[states.get(v) == "fail" for v in group["id"]]]
            ax.plot(bad[field], bad["zeta_plt_coupled_min"], linestyle="none", marker="x",
                    markersize=10, color="tab:red")
        ax.plot([], [], linestyle="none", marker="x", color="tab:red",
                label="fails the gate")
        ax.axhline(0.0, color="0.5", linewidth=0.8)
        ax.set_xlabel(f"{field} [{summary_unit(field)}]")
        ax.set_ylabel("zeta_plt_coupled_min [-]")
        ax.set_title(f"{study.path.name}: worst coupled platform damping of each variant")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best")
        buffer = io.BytesIO()
        fig.savefig(buffer, format="png", metadata={"Software": None})
    return buffer.getvalue()
