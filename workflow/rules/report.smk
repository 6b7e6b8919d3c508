# Per-mission report and archive, and the campaign summary.


localrules:
    report,
    archive,
    campaign,


rule report:
    input:
        report_inputs,
        unpack(truth_input),
        mission=mission_file,
        config="config/config.yaml",
        code=src("report_content", "report", "stages", "mission"),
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
    shell:
        "postflight report {input.mission} --results results/{wildcards.mission}"
        " --config {input.config} --out {output.html} {params.truth} > {log} 2>&1"


rule archive:
    input:
        report_inputs,
        html="results/{mission}/report.html",
        files=archive_files,
        code=src("archive"),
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
    shell:
        "postflight archive --mission {wildcards.mission} --results results/{wildcards.mission}"
        " --out {output.archive} {params.files} --config config/config.yaml"
        " {params.telemetry} > {log} 2>&1"


rule campaign:
    input:
        verdicts=expand("results/{mission}/verdict.json", mission=config["missions"]),
        reports=expand("results/{mission}/report.html", mission=config["missions"]),
        code=src("campaign", "report"),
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
        "postflight campaign {input.verdicts} --out {output.html} > {log} 2>&1"
