# The frozen validation campaign (docs/validation.md): `snakemake -j2 validation`, or a subset of it
# with `--config validation_subset=ci`. Per case: one synth of the truth, one of the same flight
# without the hidden effects (detectability reference), one analysis of the telemetry alone, one
# score; then cases.csv and report.html. Each job is single-threaded (threads: 1, NUMBA_NUM_THREADS=1).
from pathlib import Path

from postflight.cli import COMMANDS as _COMMANDS
from postflight.worlds.validation import (
    CAUSES,
    load_campaign,
    masking_members,
    select_cases,
)

# `--config validation_campaign=config/tuning.yaml` runs another campaign file (the tuning set) through
# the same rules, under results/<file stem>/ (results/validation/ for the frozen campaign).
VALIDATION_FILE = config.get("validation_campaign") or "config/validation.yaml"
VNAME = Path(VALIDATION_FILE).stem
VROOT = f"results/{VNAME}"
try:
    CAMPAIGN = load_campaign(VALIDATION_FILE)
    VALIDATION_SUBSET = config.get("validation_subset") or ""
    VALIDATION_CASES = [c["id"] for c in select_cases(CAMPAIGN, VALIDATION_SUBSET)]
except ConfigError as e:
    _fail(e)
VCASE = {c["id"]: c for c in CAMPAIGN["cases"]}
VDIR = f"{VROOT}/subset-{VALIDATION_SUBSET}" if VALIDATION_SUBSET else VROOT
VTAG = f"-{VALIDATION_SUBSET}" if VALIDATION_SUBSET else ""
# `postflight` once postflight.cli.COMMANDS lists the stage, the stage module run directly until then
VPROG = (
    "postflight"
    if "validation" in _COMMANDS
    else f"{sys.executable} -m postflight.stages.validation"
)
# What a case's synth and score compute with: its entry and the shared scenario and size settings.
# A params value, not the campaign file as an input: editing one case reruns that case alone.
VPARAMS = {
    k: json.dumps(
        {"case": c, **{s: CAMPAIGN[s] for s in ("nuisance", "sizes", "zeta_ref")}},
        sort_keys=True,
        default=str,
    )
    for k, c in VCASE.items()
}
VFILES = {
    k: [c[f] for f in ("mission", "sounding", "flown_wind") if f in c]
    for k, c in VCASE.items()
}
# The detectability reference: a second synth without the effects (none for a case without any).
VREF = {
    k: (
        {"reference": f"{VROOT}/cases/{k}/reference/truth.nc"}
        if c["kind"] != "none"
        else {}
    )
    for k, c in VCASE.items()
}

# Cases with two or more causes: one synth more per cause, the flight without it alone (does it show
# beside the other? worlds.validation.shown_causes).
VWITHOUT = {
    k: {
        f"without_{m}": f"{VROOT}/cases/{k}/without-{m}/truth.nc"
        for m in masking_members(c)
    }
    for k, c in VCASE.items()
}


wildcard_constraints:
    case="|".join(VCASE) or "[a-z]{1,2}[0-9]{3}",
    cause="|".join(CAUSES),


# The stage's source files as one input: the content hash of each, written when any of them is newer
# (so editing one reruns every job, as listing them all did). A campaign has about 500 jobs; with the
# 60 files listed on each, Snakemake's scheduler hashed ~30 000 inputs per round (input sizes, job
# rewards) and kept its own process at 45 % of a core while the synths ran (13.5 s of CPU in 30 s).
VCODE = f"{VROOT}/code.sha256"


rule validation_code:
    input:
        stage_code("validation"),
    output:
        VCODE,
    log:
        f"logs/{VNAME}/validation_code.log",
    conda:
        "../envs/postflight.yaml"
    shell:
        "sha256sum {input} > {output} 2> {log}"


# scoring reads three small files for 1.5 s of CPU: not worth a cluster submission
localrules:
    validation,
    validation_code,
    validation_report,
    score_validation_case,


rule validation:
    input:
        csv=f"{VDIR}/cases.csv",
        html=f"{VDIR}/report.html",


rule synthesize_validation_case:
    input:
        lambda w: VFILES[w.case],
        code=VCODE,
    output:
        raw=directory(f"{VROOT}/cases/{{case}}/raw"),
        truth=f"{VROOT}/cases/{{case}}/truth/truth.nc",
        scenario=f"{VROOT}/cases/{{case}}/truth/scenario.yaml",
    log:
        f"logs/{VNAME}/{{case}}/synthesize_validation_case.log",
    benchmark:
        f"benchmarks/{VNAME}/{{case}}/synthesize_validation_case.tsv"
    conda:
        "../envs/postflight.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=20,
    params:
        campaign=VALIDATION_FILE,
        case=lambda w: VPARAMS[w.case],
    shell:
        f"NUMBA_NUM_THREADS={{threads}} {VPROG} --threads {{threads}} validation synth {{params.campaign}}"
        " {wildcards.case} --scenario-out {output.scenario} --out {output.raw}"
        " --truth {output.truth} > {log} 2>&1"


rule synthesize_validation_reference:
    input:
        lambda w: VFILES[w.case],
        code=VCODE,
    output:
        truth=f"{VROOT}/cases/{{case}}/reference/truth.nc",
        scenario=f"{VROOT}/cases/{{case}}/reference/scenario.yaml",
    log:
        f"logs/{VNAME}/{{case}}/synthesize_validation_reference.log",
    benchmark:
        f"benchmarks/{VNAME}/{{case}}/synthesize_validation_reference.tsv"
    conda:
        "../envs/postflight.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=20,
    params:
        campaign=VALIDATION_FILE,
        case=lambda w: VPARAMS[w.case],
        raw=lambda w: f"{VROOT}/cases/{w.case}/reference/raw",
    shell:
        f"NUMBA_NUM_THREADS={{threads}} {VPROG} --threads {{threads}} validation synth {{params.campaign}}"
        " {wildcards.case} --reference --scenario-out {output.scenario} --out {params.raw}"
        " --truth {output.truth} > {log} 2>&1 && rm -r {params.raw}"


rule synthesize_validation_without:
    input:
        lambda w: VFILES[w.case],
        code=VCODE,
    output:
        truth=f"{VROOT}/cases/{{case}}/without-{{cause}}/truth.nc",
        scenario=f"{VROOT}/cases/{{case}}/without-{{cause}}/scenario.yaml",
    log:
        f"logs/{VNAME}/{{case}}/synthesize_validation_without-{{cause}}.log",
    benchmark:
        f"benchmarks/{VNAME}/{{case}}/synthesize_validation_without-{{cause}}.tsv"
    conda:
        "../envs/postflight.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=20,
    params:
        campaign=VALIDATION_FILE,
        case=lambda w: VPARAMS[w.case],
        raw=lambda w: f"{VROOT}/cases/{w.case}/without-{w.cause}/raw",
    shell:
        f"NUMBA_NUM_THREADS={{threads}} {VPROG} --threads {{threads}} validation synth {{params.campaign}}"
        " {wildcards.case} --without {wildcards.cause} --scenario-out {output.scenario} --out {params.raw}"
        " --truth {output.truth} > {log} 2>&1 && rm -r {params.raw}"


rule analyse_validation_case:
    input:
        raw=f"{VROOT}/cases/{{case}}/raw",
        mission=lambda w: VCASE[w.case]["mission"],
        code=VCODE,
    output:
        verdict=f"{VROOT}/cases/{{case}}/analysis/verdict.json",
    log:
        f"logs/{VNAME}/{{case}}/analyse_validation_case.log",
    benchmark:
        f"benchmarks/{VNAME}/{{case}}/analyse_validation_case.tsv"
    conda:
        "../envs/postflight.yaml"
    threads: 1
    resources:
        mem_mb=4000,
        runtime=30,
    params:
        settings=json.dumps(CAMPAIGN["analysis"], sort_keys=True, separators=(",", ":")),
        workdir=lambda w: f"{VROOT}/cases/{w.case}/analysis",
    shell:
        f"NUMBA_NUM_THREADS={{threads}} {VPROG} --threads {{threads}} validation analyse {{input.mission}}"
        " --telemetry {input.raw} --workdir {params.workdir}"
        " --settings {params.settings:q} > {log} 2>&1"


rule score_validation_case:
    input:
        unpack(lambda w: {**VREF[w.case], **VWITHOUT[w.case]}),
        verdict=f"{VROOT}/cases/{{case}}/analysis/verdict.json",
        truth=f"{VROOT}/cases/{{case}}/truth/truth.nc",
        code=VCODE,
    output:
        score=f"{VROOT}/cases/{{case}}/score.json",
    log:
        f"logs/{VNAME}/{{case}}/score_validation_case.log",
    benchmark:
        f"benchmarks/{VNAME}/{{case}}/score_validation_case.tsv"
    conda:
        "../envs/postflight.yaml"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        campaign=VALIDATION_FILE,
        case=lambda w: VPARAMS[w.case],
        reference=lambda w, input: (
            f"--reference {input.reference}" if "reference" in input.keys() else ""
        ),
        without=lambda w, input: " ".join(
            f"--without {k[len('without_'):]}={input[k]}"
            for k in input.keys()
            if k.startswith("without_")
        ),
    shell:
        f"NUMBA_NUM_THREADS={{threads}} {VPROG} --threads {{threads}} validation score {{params.campaign}}"
        " {wildcards.case} --verdict {input.verdict} --truth {input.truth}"
        " {params.reference} {params.without} --out {output.score} > {log} 2>&1"


rule validation_report:
    input:
        campaign=VALIDATION_FILE,
        scores=expand(f"{VROOT}/cases/{{case}}/score.json", case=VALIDATION_CASES),
        code=VCODE,
    output:
        csv=f"{VDIR}/cases.csv",
        html=f"{VDIR}/report.html",
    log:
        f"logs/{VNAME}/report{VTAG}.log",
    benchmark:
        f"benchmarks/{VNAME}/report{VTAG}.tsv"
    conda:
        "../envs/postflight.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    params:
        subset=VALIDATION_SUBSET,
    shell:
        f"NUMBA_NUM_THREADS={{threads}} {VPROG} --threads {{threads}} validation report {{input.campaign}}"
        " {input.scores} --csv {output.csv} --html {output.html}"
        " --subset '{params.subset}' > {log} 2>&1"
