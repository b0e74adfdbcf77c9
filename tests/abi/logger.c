/* The importer's logger of the test harness, declared exactly as
 * fmi2CallbackLogger in fmi2FunctionTypes.h (variadic), so that the FMU is
 * called back the way a C importer calls it back. It formats the message with
 * vsnprintf, as fmpy and FMI Library do, and hands the raw format and the
 * formatted message to the harness through the sink that componentEnvironment
 * points to. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

typedef void (*fmu_tests_record_fn)(void *env, const char *instance, int status,
                                    const char *category, const char *format,
                                    const char *message);

/* What componentEnvironment points to: its first member is the record function. */
typedef struct {
    fmu_tests_record_fn record;
} fmu_tests_sink;

void fmu_tests_logger(void *env, const char *instance, int status, const char *category,
                      const char *format, ...) {
    char stack[1024];
    char *message = stack;
    va_list args;
    va_start(args, format);
    va_list again;
    va_copy(again, args);
    int n = format ? vsnprintf(stack, sizeof stack, format, args) : -1;
    va_end(args);
    if (n >= (int)sizeof stack) {
        message = malloc((size_t)n + 1);
        if (message) {
            vsnprintf(message, (size_t)n + 1, format, again);
        } else {
            message = stack;
        }
    }
    va_end(again);
    if (n < 0) {
        stack[0] = '\0';
    }
    if (env) {
        ((fmu_tests_sink *)env)->record(env, instance, status, category, format, message);
    }
    if (message != stack) {
        free(message);
    }
}
