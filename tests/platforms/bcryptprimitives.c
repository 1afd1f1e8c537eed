/* TEST ONLY, never packed in an FMU: a stand-in for Windows' bcryptprimitives.dll under
 * Wine 8, which lacks it. Rust's std imports ProcessPrng from it (Windows 10 and later have
 * it); this one fills the buffer through advapi32's RtlGenRandom (SystemFunction036).
 * tests/platforms/run-win64 builds it with MinGW beside the test host. */
#include <windows.h>

BOOLEAN WINAPI SystemFunction036(PVOID buffer, ULONG length);

__declspec(dllexport) BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T length)
{
    while (length > 0) {
        ULONG chunk = length > 0x7fffffff ? 0x7fffffff : (ULONG)length;
        if (!SystemFunction036(data, chunk)) {
            return FALSE;
        }
        data += chunk;
        length -= chunk;
    }
    return TRUE;
}
