# Per-mission report and archive, and the campaign summary.


localrules:
    report,
    check_report,
    archive,
    campaign,


rule report:
    input:
        mission_results,
        unpack(truth_input),
        mission=mission_file,
        code=stage_code("report"),
    output:
        html="results/{mission}/report.html",
    log:
        "logs/{mission}/report.log",
    benchmark:
        "benchmarks/{mission}/report.tsv"
    conda:
        "../envs/postflight.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    params:
        truth=truth_option,
        settings=settings(*SECTIONS),
    shell:
        "postflight --threads {threads} report {input.mission}"
        " --results results/{wildcards.mission} --settings {params.settings:q}"
        " --out {output.html} {params.truth} > {log} 2>&1"


rule check_report:
    input:
        html="results/{mission}/report.html",
        code=stage_code("report"),
    output:
        check="results/{mission}/report_check.json",
    log:
        "logs/{mission}/check_report.log",
    conda:
        "../envs/postflight.yaml"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    shell:
        "postflight --threads {threads} check-report {input.html} --out {output.check}"
        " --screenshot results/{wildcards.mission}/figures/summary.png > {log} 2>&1"


rule archive:
    input:
        mission_results,
        html="results/{mission}/report.html",
        # after the browser check: its JSON and figures/summary.png are under results/{mission}
        # and go in the archive, so the archive's content never depends on the job order
        check="results/{mission}/report_check.json",
        files=archive_files,
        code=stage_code("archive"),
    output:
        archive="results/{mission}/{mission}-archive.tar.gz",
    log:
        "logs/{mission}/archive.log",
    benchmark:
        "benchmarks/{mission}/archive.tsv"
    conda:
        "../envs/postflight.yaml"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        files=lambda w, input: " ".join(f"--file {f}" for f in input.files),
        telemetry=archive_telemetry_option,
        settings=settings(*SECTIONS),
    shell:
        "postflight --threads {threads} archive --mission {wildcards.mission}"
        " --results results/{wildcards.mission} --out {output.archive} {params.files}"
        " --settings {params.settings:q} {params.telemetry} > {log} 2>&1"


rule campaign:
    input:
        verdicts=expand("results/{mission}/verdict.json", mission=config["missions"]),
        reports=expand("results/{mission}/report.html", mission=config["missions"]),
        missions=expand(f"{MISSION_DIR}/{{mission}}.yaml", mission=config["missions"]),
        code=stage_code("campaign"),
    output:
        html="results/campaign.html",
    log:
        "logs/campaign.log",
    benchmark:
        "benchmarks/campaign.tsv"
    conda:
        "../envs/postflight.yaml"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    shell:
        "postflight --threads {threads} campaign {input.verdicts} --missions {input.missions}"
        " --out {output.html} > {log} 2>&1"
