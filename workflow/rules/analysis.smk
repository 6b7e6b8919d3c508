# Signal analysis, modal identification and loop stability.


rule identify_modes:
    input:
        mission=mission_file,
        level1="results/{mission}/level1.nc",
        code=stage_code("modes"),
    output:
        modes="results/{mission}/modes.nc",
        figure=report(
            "results/{mission}/figures/modes.png",
            caption="../report/modes.rst",
            category="3. Modal identification",
            labels={"mission": "{mission}", "figure": "modes"},
        ),
        stabilisation=report(
            "results/{mission}/figures/stabilisation.png",
            caption="../report/stabilisation.rst",
            category="3. Modal identification",
            labels={"mission": "{mission}", "figure": "stabilisation"},
        ),
    log:
        "logs/{mission}/identify_modes.log",
    benchmark:
        "benchmarks/{mission}/identify_modes.tsv"
    conda:
        "../envs/postflight.yaml"
    threads: 2
    resources:
        mem_mb=2000,
        runtime=10,
    params:
        settings=settings("analysis"),
    shell:
        "postflight --threads {threads} modes {input.mission} --level1 {input.level1}"
        " --settings {params.settings:q} --out {output.modes}"
        " --figure-dir results/{wildcards.mission}/figures > {log} 2>&1"


rule analyse_spectra:
    input:
        mission=mission_file,
        level1="results/{mission}/level1.nc",
        modes="results/{mission}/modes.nc",
        code=stage_code("spectra"),
    output:
        spectra="results/{mission}/spectra.nc",
        band=report(
            "results/{mission}/figures/band_4hz.png",
            caption="../report/band_4hz.rst",
            category="2. The observation",
            labels={"mission": "{mission}", "figure": "band_4hz"},
        ),
        spectrogram=report(
            "results/{mission}/figures/spectrogram.png",
            caption="../report/spectrogram.rst",
            category="2. The observation",
            labels={"mission": "{mission}", "figure": "spectrogram"},
        ),
        tvc=report(
            "results/{mission}/figures/tvc_check.png",
            caption="../report/tvc_check.rst",
            category="2. The observation",
            labels={"mission": "{mission}", "figure": "tvc_check"},
        ),
    log:
        "logs/{mission}/analyse_spectra.log",
    benchmark:
        "benchmarks/{mission}/analyse_spectra.tsv"
    conda:
        "../envs/postflight.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    params:
        settings=settings("analysis"),
    shell:
        "postflight --threads {threads} spectra {input.mission} --level1 {input.level1}"
        " --modes {input.modes} --settings {params.settings:q} --out {output.spectra}"
        " --figure-dir results/{wildcards.mission}/figures > {log} 2>&1"


rule analyse_stability:
    input:
        mission=mission_file,
        trajectory="results/{mission}/trajectory.nc",
        code=stage_code("stability"),
    output:
        stability="results/{mission}/stability.nc",
        nichols=report(
            "results/{mission}/figures/nichols.png",
            caption="../report/nichols.rst",
            category="4. Control loop",
            labels={"mission": "{mission}", "figure": "nichols"},
        ),
        margins="results/{mission}/figures/margins.png",
        cnaphi=report(
            "results/{mission}/figures/cnaphi.png",
            caption="../report/cnaphi.rst",
            category="5. Aero-elasticity and wind",
            labels={"mission": "{mission}", "figure": "cnaphi"},
        ),
    log:
        "logs/{mission}/analyse_stability.log",
    benchmark:
        "benchmarks/{mission}/analyse_stability.tsv"
    conda:
        "../envs/postflight.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=20,
    shell:
        "postflight --threads {threads} stability {input.mission} --trajectory {input.trajectory}"
        " --out {output.stability} --figure-dir results/{wildcards.mission}/figures > {log} 2>&1"


rule reconstruct_wind:
    input:
        mission=mission_file,
        level1="results/{mission}/level1.nc",
        trajectory="results/{mission}/trajectory.nc",
        sounding="results/{mission}/sounding.dat",
        code=stage_code("wind_reconstruction"),
    output:
        reconstruction="results/{mission}/wind_reconstruction.nc",
    log:
        "logs/{mission}/reconstruct_wind.log",
    benchmark:
        "benchmarks/{mission}/reconstruct_wind.tsv"
    conda:
        "../envs/postflight.yaml"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    shell:
        "postflight --threads {threads} reconstruct-wind {input.mission} --level1 {input.level1}"
        " --trajectory {input.trajectory} --sounding {input.sounding}"
        " --out {output.reconstruction} > {log} 2>&1"


rule reconstruct_modal_force:
    input:
        mission=mission_file,
        level1="results/{mission}/level1.nc",
        trajectory="results/{mission}/trajectory.nc",
        modes="results/{mission}/modes.nc",
        code=stage_code("modal_force"),
    output:
        modal_force="results/{mission}/modal_force.nc",
    log:
        "logs/{mission}/reconstruct_modal_force.log",
    benchmark:
        "benchmarks/{mission}/reconstruct_modal_force.tsv"
    conda:
        "../envs/postflight.yaml"
    threads: 1
    resources:
        mem_mb=1500,
        runtime=10,
    shell:
        "postflight --threads {threads} reconstruct-modal-force {input.mission} --level1 {input.level1}"
        " --trajectory {input.trajectory} --modes {input.modes}"
        " --out {output.modal_force} > {log} 2>&1"
