"""The build step as a package: `swaygen build`, `validate` and `merge` below the command line.

    sources       which files a build reads (discovery), and who owns output (`source_id`)
    compiling     parse, check and compile them (the compiler is imported only then)
    manifests     the manifests in an output folder: read once, checked, merged
    outputs       ownership: leftovers, a user's files, effect names' folders, pruning
    writing       one source's folders, staged and swapped in together
    engine_files  the Unity driver and ShaderGUI (`swaygen-unity/`)
    result        `BuildResult`
    messages      how the build step names files in its messages
    build         `build()`: runs the above under the output folder's lock
    cache         `.swaygen-cache.json`: what was built from what, and what validated
    fileio        atomic writes, staged folders, the folder lock
    shard, merge  `--shard K/N` and `swaygen merge`
    depfile       `--depfile`
    jobs          validation jobs from manifests
    validation    the validating commands' run: validators, table, findings, Unity's mcs

Nothing is imported here: each command imports the modules it needs.
"""
