"""The one exception type for bad user input: it always names the file or key at fault."""


class InputError(Exception):
    """Bad recording, image, metadata or config. The message names the culprit and the problem."""

    def __init__(self, where: object, problem: str):
        self.where = str(where)
        self.problem = problem
        super().__init__(f"{self.where}: {problem}")
