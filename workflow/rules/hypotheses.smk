# Nominal reconstruction, the six hypotheses and the verdict (the lead's stages).


rule reconstruct:
    input:
        mission=mission_file,
        level1="results/{mission}/level1.nc",
        trajectory="results/{mission}/trajectory.nc",
        sounding="results/{mission}/sounding.dat",
        modes="results/{mission}/modes.nc",
        code=src(
            "reconstruct",
            "features",
            "simulate",
            "control",
            "dynamics",
            "wind",
            "mission",
        ),
    output:
        reconstruction="results/{mission}/reconstruction.nc",
        summary="results/{mission}/discrepancy.json",
    log:
        "logs/{mission}/reconstruct.log",
    benchmark:
        "benchmarks/{mission}/reconstruct.tsv"
    conda:
        "../envs/postflight.yaml"
    threads: 2
    resources:
        mem_mb=4000,
        runtime=30,
    params:
        simulation=config["simulation"],
        analysis=config["analysis"],
    shell:
        "postflight reconstruct {input.mission} --level1 {input.level1}"
        " --trajectory {input.trajectory} --sounding {input.sounding} --modes {input.modes}"
        " --config config/config.yaml --out {output.reconstruction} --summary {output.summary}"
        " > {log} 2>&1"


rule simulate_hypothesis:
    input:
        mission=mission_file,
        level1="results/{mission}/level1.nc",
        trajectory="results/{mission}/trajectory.nc",
        sounding="results/{mission}/sounding.dat",
        modes="results/{mission}/modes.nc",
        reconstruction="results/{mission}/reconstruction.nc",
        code=src(
            "hypotheses",
            "features",
            "simulate",
            "control",
            "dynamics",
            "wind",
            "mission",
        ),
    output:
        netcdf="results/{mission}/hypotheses/{hypothesis}.nc",
        summary="results/{mission}/hypotheses/{hypothesis}.json",
    log:
        "logs/{mission}/simulate_hypothesis/{hypothesis}.log",
    benchmark:
        "benchmarks/{mission}/simulate_hypothesis/{hypothesis}.tsv"
    conda:
        "../envs/postflight.yaml"
    threads: 2
    resources:
        mem_mb=4000,
        runtime=60,
    params:
        settings=lambda w: config["hypotheses"][w.hypothesis],
        simulation=config["simulation"],
    shell:
        "postflight hypothesis {wildcards.hypothesis} {input.mission} --level1 {input.level1}"
        " --trajectory {input.trajectory} --sounding {input.sounding} --modes {input.modes}"
        " --reconstruction {input.reconstruction} --config config/config.yaml"
        " --out {output.netcdf} --summary {output.summary} > {log} 2>&1"


rule verdict:
    input:
        mission=mission_file,
        level1="results/{mission}/level1.nc",
        trajectory="results/{mission}/trajectory.nc",
        sounding="results/{mission}/sounding.dat",
        modes="results/{mission}/modes.nc",
        reconstruction="results/{mission}/reconstruction.nc",
        hypotheses=expand(
            "results/{{mission}}/hypotheses/{hypothesis}.json", hypothesis=HYPOTHESES
        ),
        code=src("verdict", "features", "simulate", "control", "dynamics", "mission"),
    output:
        verdict="results/{mission}/verdict.json",
        netcdf="results/{mission}/verdict.nc",
        extended="results/{mission}/extended.nc",
    log:
        "logs/{mission}/verdict.log",
    benchmark:
        "benchmarks/{mission}/verdict.tsv"
    conda:
        "../envs/postflight.yaml"
    threads: 2
    resources:
        mem_mb=4000,
        runtime=30,
    params:
        verdict=config["verdict"],
    shell:
        "postflight verdict {input.mission} --level1 {input.level1}"
        " --trajectory {input.trajectory} --sounding {input.sounding} --modes {input.modes}"
        " --reconstruction {input.reconstruction} --hypotheses {input.hypotheses}"
        " --config config/config.yaml --out {output.verdict} --netcdf {output.netcdf}"
        " --extended {output.extended} > {log} 2>&1"
